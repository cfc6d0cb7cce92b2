"""Type stubs of `cinet`, the Python bindings of the cinet Rust core."""

import os
from typing import Any, Iterable, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__version__: str
__all__ = ["__version__", "LDA", "ContextModel", "synth", "read_scenes", "Error", "SceneError"]

_Scene = Sequence[str]
"""A scene: its object labels (a label twice counts twice)."""
_Scenes = Union[str, os.PathLike, Iterable[_Scene]]
"""Scenes: the path of a JSON Lines file, or an iterable of scenes."""

class Error(ValueError):
    """What the cinet core refuses; the message is the core's."""

class SceneError(Error):
    """A line of a scene file that is not a valid scene."""

    file: str
    line: int
    problem: str

@final
class LDA:
    """LDA with `k` contexts fitted by collapsed Gibbs sampling (`cinet fit`)."""

    def __new__(
        cls, k: int, alpha: float = 0.9, beta: float = 0.01, seed: int = 0,
        threads: Optional[int] = None, sampler: str = "exact",
    ) -> "LDA": ...
    def add_scene(self, scene: _Scene) -> int:
        """Adds one scene before the first fit; returns its index."""
    def add_scenes(
        self,
        scenes: _Scenes,
        objects_field: Optional[str] = None,
        format: str = "auto",
        min_score: Optional[float] = None,
    ) -> int:
        """Adds scenes (or a JSON Lines file's) before the first fit; returns how many."""
    def fit(self, sweeps: int = 200) -> None:
        """Runs `sweeps` Gibbs sweeps (the first call starts the chain, later ones continue it)."""
    @property
    def k(self) -> int: ...
    @property
    def alpha(self) -> float: ...
    @property
    def beta(self) -> float: ...
    @property
    def objects(self) -> list[str]:
        """The object labels, in the column order of `phi`."""
    @property
    def scenes(self) -> int: ...
    @property
    def tokens(self) -> int: ...
    @property
    def sweeps(self) -> int: ...
    @property
    def phi(self) -> npt.NDArray[np.float64]:
        """p(object | context), K x objects."""
    @property
    def theta(self) -> npt.NDArray[np.float64]:
        """p(context | scene), scenes x K."""
    @property
    def log_likelihood(self) -> float: ...
    def top_objects(self, c: int, n: int = 10) -> list[Tuple[str, float]]:
        """The `n` most probable objects of context `c`, with p(object | c)."""
    def infer(
        self, scene: _Scene, states: int = 50, states_every: int = 1
    ) -> npt.NDArray[np.float64]:
        """p(context | scene) of a new scene, contexts held fixed and averaged
        over `states` states of the chain `states_every` sweeps apart (`cinet
        infer --states --states-every`)."""
    def save(self, path: Union[str, os.PathLike]) -> None:
        """Writes the model file (`cinet fit --out`'s format)."""
    @staticmethod
    def load(path: Union[str, os.PathLike]) -> "LDA":
        """Reads an LDA model file, or a context model file's LDA state."""

@final
class ContextModel:
    """A context model whose number of contexts grows when its policy says so."""

    def __new__(
        cls,
        policy: str = "cinet",
        *,
        alpha: Optional[float] = None,
        beta: Optional[float] = None,
        max_contexts: Optional[int] = None,
        seed: Optional[int] = None,
        threshold: float = 0.5,
        net: Optional[Union[str, os.PathLike]] = None,
        warmup: int = 100,
        decide_every: int = 1,
        learn_priors: bool = False,
    ) -> "ContextModel": ...
    def estimate(
        self,
        scenes: _Scenes,
        sweep: Optional[int] = None,
        objects_field: Optional[str] = None,
        format: str = "auto",
        min_score: Optional[float] = None,
    ) -> dict[str, Any]:
        """Grows the model over a whole corpus (`cinet estimate`); returns its `--json` fields (a UserWarning if the network policy meets scenes of under 20 objects, or of each object once)."""
    def step(self, scene: _Scene) -> Tuple[bool, Optional[float], npt.NDArray[np.float64]]:
        """Learns one scene (`cinet run`): (context added, p(add) or None, the scene's theta); a UserWarning once, at the first decision, if the network policy has met scenes as `estimate` warns of."""
    def settle(self) -> Optional[Tuple[int, int]]:
        """Ends the input as `cinet run` does: (contexts before, after), or None if the policy does not count."""
    @property
    def contexts(self) -> int: ...
    @property
    def scenes(self) -> int: ...
    @property
    def policy(self) -> str: ...
    @property
    def lda(self) -> LDA:
        """A copy of the model's LDA state."""
    def inspect(self, top: int = 10) -> dict[str, Any]:
        """What each context is (`cinet inspect --json`)."""
    def infer(
        self, scene: _Scene, states: int = 50, states_every: int = 1
    ) -> npt.NDArray[np.float64]:
        """p(context | scene) of a scene, contexts held fixed (`cinet infer`),
        averaged over `states` states of the chain `states_every` sweeps apart
        (1 state: the current state, cheaper after each `step`)."""
    def missing(
        self,
        scene: _Scene,
        top: int = 10,
        states: int = 50,
        states_every: int = 1,
        neighbours: int = 0,
        neighbour_share: float = 0.8,
        completer: Optional[Union[str, os.PathLike]] = None,
        completer_share: float = 0.35,
    ) -> list[Tuple[str, float]]:
        """The objects most likely missing from a scene (`cinet missing`)."""
    def outlier(
        self,
        scene: _Scene,
        states: int = 50,
        states_every: int = 1,
        neighbours: int = 0,
        neighbour_share: float = 0.8,
        completer: Optional[Union[str, os.PathLike]] = None,
        completer_share: float = 0.35,
    ) -> Tuple[Optional[str], list[Tuple[str, float]]]:
        """The object least explained by the rest (`cinet outlier`), and every score."""
    def save(self, path: Union[str, os.PathLike]) -> None:
        """Writes the context model file (`cinet estimate/run --out`'s format)."""
    @staticmethod
    def load(
        path: Union[str, os.PathLike],
        policy: str = "cinet",
        *,
        threshold: float = 0.5,
        net: Optional[Union[str, os.PathLike]] = None,
        warmup: int = 100,
        decide_every: int = 1,
    ) -> "ContextModel":
        """Reads a context model file and goes on from it (`cinet run --resume`)."""

def synth(
    contexts: int,
    scenes: int,
    *,
    objects: int = 1000,
    scene_size: float = 100.0,
    poisson: bool = False,
    presence_only: bool = False,
    alpha: float = 0.9,
    beta: float = 0.01,
    seed: int = 0,
    out: Optional[Union[str, os.PathLike]] = None,
) -> Tuple[list[list[str]], dict[str, Any]]:
    """Samples a corpus from the LDA generative model (`cinet synth`): (scenes, truth)."""

def read_scenes(
    path: Union[str, os.PathLike],
    objects_field: Optional[str] = None,
    format: str = "auto",
    min_score: Optional[float] = None,
) -> list[list[str]]:
    """The scenes of a JSON Lines file, each a list of labels."""
