"""Odd input never panics: every entry point answers or raises a Python
exception (a panic would surface as pyo3's PanicException, a BaseException
that these tests do not catch)."""

import math

import pytest

import cinet

ODD_SCENES = [[], [""], ["\x00", "é" * 1000], ["a"] * 1000, ["never", "seen"]]
REFUSED = (ValueError, TypeError, OverflowError, IndexError, OSError)


def test_odd_scenes_are_answered():
    lda = cinet.LDA(3, seed=1)
    for scene in ODD_SCENES:
        lda.add_scene(scene)
    lda.fit(5)
    model = cinet.ContextModel("fixed:3", warmup=0)
    for scene in ODD_SCENES * 3:
        assert lda.infer(scene).shape == (3,)
        added, p, theta = model.step(scene)
        assert theta.shape == (model.contexts,)
        model.missing(scene, 0)
        model.missing(scene, 10**6)
        model.outlier(scene)
    assert lda.top_objects(0, 10**6)
    assert len(model.inspect(top=0)["contexts"]) == 3


@pytest.mark.parametrize("call", [
    lambda: cinet.LDA(1, alpha=math.nan),
    lambda: cinet.LDA(1, beta=math.inf),
    lambda: cinet.LDA(10**6),
    lambda: cinet.LDA(-1),
    lambda: cinet.LDA(2, seed=-1),
    lambda: cinet.synth(1, 1, scene_size=math.inf),
    lambda: cinet.synth(1, 1, scene_size=math.nan, poisson=True),
    lambda: cinet.synth(1, 1, scene_size=-3, poisson=True),
    lambda: cinet.synth(1, 1, objects=0),
    lambda: cinet.synth(1, 1, alpha=0),
    lambda: cinet.ContextModel(decide_every=0),
    lambda: cinet.ContextModel(max_contexts=10**9),
    lambda: cinet.ContextModel(alpha=math.nan),
    lambda: cinet.ContextModel("fixed:0"),
    lambda: cinet.ContextModel("fixed:-2"),
    lambda: cinet.ContextModel(net="/no/such/net.safetensors"),
    lambda: cinet.ContextModel().estimate([["a", "b"]], sweep=0),
    lambda: cinet.ContextModel().estimate([]),
    lambda: cinet.ContextModel().estimate("/no/such/scenes.jsonl"),
    lambda: cinet.ContextModel().estimate([["a"], "not a scene"]),
    lambda: cinet.ContextModel().estimate([["a"]], objects_field="a..b"),
    lambda: cinet.ContextModel().estimate([["a"]], min_score=math.nan),
    lambda: cinet.ContextModel().step(["a", 3]),
    lambda: cinet.read_scenes("/"),
    lambda: cinet.ContextModel.load("/no/such/model.json"),
])
def test_odd_arguments_raise(call):
    with pytest.raises(REFUSED):
        call()


def test_damaged_files_are_refused(tmp_path):
    lda = cinet.LDA(2)
    lda.add_scenes([["cup", "plate"], ["bed"]])
    lda.fit(3)
    path = tmp_path / "model.json"
    lda.save(path)
    whole = path.read_bytes()
    for damaged in (whole[: len(whole) // 2], whole.replace(b"cup", b"cap"), b"\xff\xfe", b""):
        path.write_bytes(damaged)
        with pytest.raises(cinet.Error):
            cinet.LDA.load(path)
        with pytest.raises(cinet.Error):
            cinet.ContextModel.load(path)
