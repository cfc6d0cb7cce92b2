"""cinet.ContextModel against `cinet estimate`, `run`, `inspect`, `missing`
and `outlier`: the same answers and the same files, both ways."""

import inspect
import json
import warnings

import numpy as np
import pytest

import cinet
from conftest import json_lines


def test_estimate_is_the_clis(cli, corpus, tmp_path):
    out = tmp_path / "cli.context.json"
    want = json.loads(cli("estimate", "--scenes", corpus, "--json", "--out", out))
    model = cinet.ContextModel()
    got = model.estimate(corpus)
    for field in ("contexts", "alpha", "trace", "assignments"):
        assert got[field] == want[field], field
    assert model.contexts == want["contexts"] and model.scenes == 300
    mine = tmp_path / "py.context.json"
    model.save(mine)
    assert mine.read_bytes() == out.read_bytes()
    # The scenes as Python lists are the same corpus as the file.
    again = cinet.ContextModel()
    assert again.estimate(cinet.read_scenes(corpus)) == got


def test_learned_priors_are_the_clis(cli, corpus, tmp_path):
    out = tmp_path / "cli.context.json"
    flags = ("--policy", "fixed:3", "--learn-priors", "--json", "--out", out)
    want = json.loads(cli("estimate", "--scenes", corpus, *flags))
    model = cinet.ContextModel(policy="fixed:3", learn_priors=True)
    got = model.estimate(corpus)
    assert got["learned_priors"] == want["learned_priors"]
    assert got["learned_priors"]["alpha"] != 0.9 and got["beta"] == 0.01
    mine = tmp_path / "py.context.json"
    model.save(mine)
    assert mine.read_bytes() == out.read_bytes()
    assert cinet.ContextModel(policy="fixed:3").estimate(corpus)["learned_priors"] is None


def test_the_online_loop_is_cinet_run(cli, corpus, tmp_path):
    out = tmp_path / "cli.run.json"
    lines = json_lines(cli("run", "--scenes", corpus, "--warmup", 20, "--json", "--out", out))
    want, summary = lines[:-1], lines[-1]["summary"]
    model = cinet.ContextModel(warmup=20)
    added = []
    for i, scene in enumerate(cinet.read_scenes(corpus)):
        grew, p, theta = model.step(scene)
        assert p == want[i]["p_increment"], i
        assert np.array_equal(theta, np.array(want[i]["theta"])), i
        assert model.contexts == want[i]["contexts"], i
        if grew:
            added.append(i)
    assert added == summary["increments"] and model.contexts == summary["contexts"]
    mine = tmp_path / "py.run.json"
    model.save(mine)
    assert mine.read_bytes() == out.read_bytes()


def test_the_end_of_the_input_settles_as_cinet_run_does(cli, corpus, tmp_path):
    scenes = cinet.read_scenes(corpus)[:120]
    first = tmp_path / "first.jsonl"
    first.write_text("".join(json.dumps({"objects": s}) + "\n" for s in scenes))
    out = tmp_path / "cli.run.json"
    lines = json_lines(cli("run", "--scenes", first, "--policy", "heldout", "--json",
                           "--out", out))
    summary = lines[-1]["summary"]
    model = cinet.ContextModel(policy="heldout")
    for scene in scenes:
        model.step(scene)
    before = model.contexts
    assert model.settle() == (before, summary["settled"]["contexts"])
    assert summary["settled"]["from"] == before and summary["settled"]["scenes"] == 120
    mine = tmp_path / "py.run.json"
    model.save(mine)
    assert mine.read_bytes() == out.read_bytes()
    # A policy that decides scene by scene does not settle.
    assert cinet.ContextModel().settle() is None


def test_a_model_saved_from_python_resumes_in_the_cli(cli, corpus, tmp_path):
    scenes = cinet.read_scenes(corpus)
    first, rest = tmp_path / "first.jsonl", tmp_path / "rest.jsonl"
    first.write_text("".join(json.dumps({"objects": s}) + "\n" for s in scenes[:150]))
    rest.write_text("".join(json.dumps({"objects": s}) + "\n" for s in scenes[150:]))
    whole = tmp_path / "whole.json"
    cli("run", "--scenes", corpus, "--warmup", 20, "--out", whole)

    model = cinet.ContextModel(warmup=20)
    for scene in scenes[:150]:
        model.step(scene)
    half = tmp_path / "half.json"
    model.save(half)
    resumed = tmp_path / "resumed.json"
    cli("run", "--scenes", rest, "--resume", half, "--warmup", 20, "--out", resumed)
    assert resumed.read_bytes() == whole.read_bytes()

    # And the other way: the CLI's half, resumed in Python.
    cli_half = tmp_path / "cli_half.json"
    cli("run", "--scenes", first, "--warmup", 20, "--out", cli_half)
    back = cinet.ContextModel.load(cli_half, warmup=20)
    for scene in scenes[150:]:
        back.step(scene)
    mine = tmp_path / "py_resumed.json"
    back.save(mine)
    assert mine.read_bytes() == whole.read_bytes()


@pytest.fixture(scope="module")
def estimated(cli, corpus, tmp_path_factory):
    """A context model file written by `cinet estimate`, and that model loaded in Python."""
    path = tmp_path_factory.mktemp("model") / "context.json"
    cli("estimate", "--scenes", corpus, "--out", path)
    return path, cinet.ContextModel.load(path)


def test_inspect_is_the_clis(cli, estimated):
    path, model = estimated
    want = json.loads(cli("inspect", "--model", path, "--top", 4, "--json"))
    got = model.inspect(top=4)
    assert got["contexts"] == want["contexts"]
    assert (got["scenes"], got["objects"], got["tokens"]) == (
        want["scenes"], want["objects"], want["tokens"])


def test_missing_and_outlier_are_the_clis(cli, corpus, estimated):
    path, model = estimated
    missing = json_lines(cli("missing", "--model", path, "--scenes", corpus, "--top", 3,
                             "--json"))
    outlier = json_lines(cli("outlier", "--model", path, "--scenes", corpus, "--json"))
    for i, scene in enumerate(cinet.read_scenes(corpus)[:50]):
        got = model.missing(scene, 3)
        assert got == [(m["object"], m["p"]) for m in missing[i]["missing"]], i
        label, scores = model.outlier(scene)
        assert label == outlier[i]["outlier"], i
        assert dict(scores) == outlier[i]["scores"], i


def test_states_are_the_clis_and_one_is_the_current_state(cli, corpus, estimated):
    path, model = estimated
    one = json_lines(cli("missing", "--model", path, "--scenes", corpus, "--top", 3,
                         "--states", 1, "--json"))
    scene = cinet.read_scenes(corpus)[0]
    assert model.missing(scene, 3, states=1) == [(m["object"], m["p"]) for m in one[0]["missing"]]
    assert model.missing(scene, 3, states=1) != model.missing(scene, 3)
    assert not np.array_equal(model.infer(scene, states=1), model.infer(scene))
    with pytest.raises(ValueError, match="states must be at least 1"):
        model.outlier(scene, states=0)


def test_states_every_is_the_clis(cli, corpus, estimated):
    path, model = estimated
    spaced = json_lines(cli("missing", "--model", path, "--scenes", corpus, "--top", 3,
                            "--states", 5, "--states-every", 4, "--json"))
    scene = cinet.read_scenes(corpus)[0]
    got = model.missing(scene, 3, states=5, states_every=4)
    assert got == [(m["object"], m["p"]) for m in spaced[0]["missing"]]
    assert got != model.missing(scene, 3, states=5)
    with pytest.raises(ValueError, match="states_every must be at least 1"):
        model.infer(scene, states_every=0)


def test_neighbours_are_the_clis(cli, corpus, estimated):
    path, model = estimated
    scene = cinet.read_scenes(corpus)[0]
    args = ("--model", path, "--scenes", corpus, "--states", 5, "--neighbours", 20,
            "--neighbour-share", 0.5, "--json")
    mixed = json_lines(cli("missing", *args, "--top", 3))
    got = model.missing(scene, 3, states=5, neighbours=20, neighbour_share=0.5)
    assert got == [(m["object"], m["p"]) for m in mixed[0]["missing"]]
    assert got != model.missing(scene, 3, states=5)
    odd = json_lines(cli("outlier", *args))[0]
    label, scores = model.outlier(scene, states=5, neighbours=20, neighbour_share=0.5)
    assert (label, dict(scores)) == (odd["outlier"], odd["scores"])
    with pytest.raises(ValueError, match="neighbour_share must be from 0 to 1"):
        model.missing(scene, neighbours=5, neighbour_share=1.5)
    # The default share is the CLI's.
    default = inspect.signature(cinet.ContextModel.missing).parameters["neighbour_share"].default
    assert f"to 1 [default: {default}]" in cli("missing", "--help")


def test_a_completer_is_the_clis(cli, corpus, estimated, tmp_path):
    path, model = estimated
    net = str(tmp_path / "c.safetensors")
    cli("train-completer", "--model", path, "--out", net, "--hidden", 16, "--epochs", 2)
    scene = cinet.read_scenes(corpus)[0]
    args = ("--model", path, "--scenes", corpus, "--states", 5, "--neighbours", 20,
            "--completer", net, "--completer-share", 0.4, "--json")
    mixed = json_lines(cli("missing", *args, "--top", 3))
    kw = dict(states=5, neighbours=20, completer=net, completer_share=0.4)
    got = model.missing(scene, 3, **kw)
    assert got == [(m["object"], m["p"]) for m in mixed[0]["missing"]]
    assert got != model.missing(scene, 3, states=5, neighbours=20)
    odd = json_lines(cli("outlier", *args))[0]
    label, scores = model.outlier(scene, **kw)
    assert (label, dict(scores)) == (odd["outlier"], odd["scores"])
    with pytest.raises(ValueError, match="completer_share must be from 0 to 1"):
        model.missing(scene, completer=net, completer_share=1.5)
    with pytest.raises(OSError):
        model.missing(scene, completer=str(tmp_path / "nope"))
    default = inspect.signature(cinet.ContextModel.missing).parameters["completer_share"].default
    assert f"to 1; the contexts and the neighbours, mixed as `--neighbour-share` says, have the rest [default: {default}]" in " ".join(cli("missing", "--help").split())


def test_the_lda_state_is_an_lda(estimated):
    _, model = estimated
    lda = model.lda
    assert lda.phi.shape == (model.contexts, len(lda.objects))
    assert lda.theta.shape == (model.scenes, model.contexts)
    assert np.array_equal(model.infer(["o001", "o002"]), lda.infer(["o001", "o002"]))
    path, _ = estimated
    assert np.array_equal(cinet.LDA.load(path).phi, lda.phi)


def test_policies_and_errors(corpus, tmp_path):
    fixed = cinet.ContextModel("fixed:2")
    assert fixed.estimate(corpus)["contexts"] == 2
    assert fixed.policy == "fixed:2"
    metric = cinet.ContextModel("metric:caojuan2009", max_contexts=4)
    assert 1 <= metric.estimate(corpus)["contexts"] <= 4
    with pytest.raises(cinet.Error, match="use `cinet estimate`"):
        metric.step(["o001"])
    with pytest.raises(cinet.Error, match='unknown policy "nope"'):
        cinet.ContextModel("nope")
    with pytest.raises(cinet.Error, match="threshold"):
        cinet.ContextModel(threshold=2.0)
    with pytest.raises(cinet.Error, match="max-contexts"):
        cinet.ContextModel(max_contexts=0)
    with pytest.raises(cinet.Error, match="no objects"):
        cinet.ContextModel().estimate([[], []])
    lda_file = tmp_path / "lda.json"
    lda = cinet.LDA(2)
    lda.add_scenes(corpus)
    lda.fit(5)
    lda.save(lda_file)
    with pytest.raises(cinet.Error, match="not a cinet context model"):
        cinet.ContextModel.load(lda_file)


def test_the_network_on_sparse_or_presence_only_scenes_warns_towards_heldout():
    sparse = [[f"o{(i * 7 + j) % 40}" for j in range(6)] for i in range(60)]
    with pytest.warns(UserWarning, match=r'ContextModel\(policy="heldout"\)'):
        cinet.ContextModel().estimate(sparse)
    once = [[f"o{(i * 7 + j) % 40}" for j in range(30)] for i in range(60)]
    with pytest.warns(UserWarning, match="each object at most once"):
        cinet.ContextModel().estimate(once)
    dense = [[f"o{(i * 7 + j) % 40}" for j in range(60)] for i in range(60)]
    for model, scenes in ((cinet.ContextModel(), dense), (cinet.ContextModel("fixed:2"), sparse)):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            model.estimate(scenes)


def test_step_warns_once_at_the_first_decision_on_sparse_scenes():
    sparse = [[f"o{(i * 7 + j) % 40}" for j in range(6)] for i in range(12)]
    model = cinet.ContextModel(warmup=4)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for scene in sparse:
            model.step(scene)
    notes = [w for w in caught if 'ContextModel(policy="heldout")' in str(w.message)]
    assert len(notes) == 1, [str(w.message) for w in caught]
    assert "6.0 objects on average" in str(notes[0].message)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        other = cinet.ContextModel("fixed:2", warmup=4)
        for scene in sparse:
            other.step(scene)
