"""cinet.LDA against `cinet fit`: the same corpus, seed and sweeps give the
same model, bit for bit, and the files go both ways."""

import _thread
import json
import threading
import time

import numpy as np
import pytest

import cinet


def fitted(corpus, k=4, seed=7, sweeps=50) -> cinet.LDA:
    lda = cinet.LDA(k, seed=seed)
    lda.add_scenes(corpus)
    lda.fit(sweeps)
    return lda


def test_a_fit_is_the_clis_bit_for_bit(cli, corpus, tmp_path):
    out = tmp_path / "cli.model.json"
    fit = json.loads(cli("fit", "--scenes", corpus, "--contexts", 4, "--seed", 7,
                         "--sweeps", 50, "--json", "--out", out))
    lda = fitted(corpus)
    assert lda.objects == fit["objects"]
    assert np.array_equal(lda.phi, np.array(fit["p_object_given_context"]))
    assert lda.log_likelihood == fit["log_likelihood"]
    assert (lda.scenes, lda.tokens, lda.sweeps) == (fit["scenes"], fit["tokens"], 50)
    mine = tmp_path / "py.model.json"
    lda.save(mine)
    assert mine.read_bytes() == out.read_bytes()


@pytest.mark.parametrize("sampler", ["exact", "interleaved"])
def test_threads_run_the_partitioned_sampler_of_cinet_fit(cli, corpus, tmp_path, sampler):
    out = tmp_path / "cli.threads.json"
    cli("fit", "--scenes", corpus, "--contexts", 4, "--seed", 7, "--sweeps", 50,
        "--threads", 2, "--sampler", sampler, "--out", out)
    fits = []
    for threads in (1, 2):
        lda = cinet.LDA(4, seed=7, threads=threads, sampler=sampler)
        lda.add_scenes(corpus)
        lda.fit(20)
        lda.fit(30)
        fits.append(lda)
    # The same model on one thread and on two, and the CLI's file.
    assert np.array_equal(fits[0].phi, fits[1].phi)
    mine = tmp_path / "py.threads.json"
    fits[1].save(mine)
    assert mine.read_bytes() == out.read_bytes()
    # A chain of its own: not the one-thread sampler's.
    one = cinet.LDA(4, seed=7, sampler=sampler)
    one.add_scenes(corpus)
    one.fit(50)
    assert not np.array_equal(fits[0].phi, one.phi)
    with pytest.raises(ValueError, match="threads"):
        cinet.LDA(4, threads=0)


def test_the_interleaved_sampler_is_the_clis(cli, corpus, tmp_path):
    out = tmp_path / "cli.interleaved.json"
    cli("fit", "--scenes", corpus, "--contexts", 4, "--seed", 7, "--sweeps", 50,
        "--sampler", "interleaved", "--out", out)
    lda = cinet.LDA(4, seed=7, sampler="interleaved")
    lda.add_scenes(corpus)
    lda.fit(20)
    lda.fit(30)
    mine = tmp_path / "py.interleaved.json"
    lda.save(mine)
    assert mine.read_bytes() == out.read_bytes()
    # Not the exact chain.
    assert not np.array_equal(lda.phi, fitted(corpus).phi)
    with pytest.raises(ValueError, match="exact or interleaved"):
        cinet.LDA(4, sampler="fast")


def test_another_seed_is_another_fit(corpus):
    assert not np.array_equal(fitted(corpus, seed=7).phi, fitted(corpus, seed=8).phi)


def test_scenes_added_one_by_one_fit_as_the_file(corpus):
    lda = cinet.LDA(4, seed=7)
    for scene in cinet.read_scenes(corpus):
        lda.add_scene(scene)
    lda.fit(50)
    assert np.array_equal(lda.phi, fitted(corpus).phi)


def test_fits_in_parts_continue_one_chain(corpus):
    lda = cinet.LDA(4, seed=7)
    lda.add_scenes(corpus)
    lda.fit(20)
    lda.fit(30)
    assert lda.sweeps == 50
    assert np.array_equal(lda.phi, fitted(corpus).phi)


def test_numpy_shapes(corpus):
    lda = fitted(corpus)
    v = len(lda.objects)
    assert lda.phi.shape == (4, v) and lda.phi.dtype == np.float64
    assert lda.theta.shape == (300, 4)
    assert np.allclose(lda.phi.sum(axis=1), 1) and np.allclose(lda.theta.sum(axis=1), 1)
    theta = lda.infer(["o001", "o002", "never seen"])
    assert theta.shape == (4,) and np.isclose(theta.sum(), 1)
    assert np.allclose(lda.infer(["never seen"]), 0.25)


def test_top_objects_are_the_largest_of_phi(corpus):
    lda = fitted(corpus)
    top = lda.top_objects(2, 5)
    row = lda.phi[2]
    assert [p for _, p in top] == sorted(row, reverse=True)[:5]
    assert [o for o, _ in top] == [lda.objects[i] for i in np.argsort(-row, kind="stable")[:5]]
    with pytest.raises(IndexError, match="context 4 of a model of 4"):
        lda.top_objects(4, 5)


def test_a_model_saved_from_python_serves_the_cli(cli, corpus, tmp_path):
    lda = fitted(corpus)
    path = tmp_path / "py.model.json"
    lda.save(path)
    shown = json.loads(cli("inspect", "--model", path, "--json"))
    assert len(shown["contexts"]) == 4 and shown["scenes"] == 300
    infer = [json.loads(line) for line in cli("infer", "--model", path, "--scenes", corpus,
                                             "--json").splitlines()]
    scenes = cinet.read_scenes(corpus)
    assert np.array_equal(np.array(infer[3]["theta"]), lda.infer(scenes[3]))


def test_a_model_saved_by_the_cli_loads_in_python(cli, corpus, tmp_path):
    path = tmp_path / "cli.model.json"
    cli("fit", "--scenes", corpus, "--contexts", 4, "--seed", 7, "--sweeps", 30, "--out", path)
    lda = cinet.LDA.load(path)
    assert (lda.k, lda.sweeps) == (4, 30)
    # Its chain goes on where the CLI's stopped: 30 + 20 sweeps are the 50 of one fit.
    lda.fit(20)
    assert np.array_equal(lda.phi, fitted(corpus).phi)


def test_misuse_raises_with_the_reason(corpus, tmp_path):
    with pytest.raises(cinet.Error, match="contexts = 0"):
        cinet.LDA(0)
    with pytest.raises(ValueError, match="alpha"):
        cinet.LDA(3, alpha=-1)
    empty = cinet.LDA(3)
    with pytest.raises(cinet.Error, match="not fitted"):
        empty.phi
    with pytest.raises(cinet.Error, match="nothing to model"):
        empty.fit(10)
    lda = fitted(corpus)
    with pytest.raises(cinet.Error, match="before the first fit"):
        lda.add_scene(["a"])
    with pytest.raises(TypeError, match="sequence of label strings"):
        cinet.LDA(3).add_scene("a lone string")
    with pytest.raises(FileNotFoundError, match="nowhere.json"):
        cinet.LDA.load(tmp_path / "nowhere.json")
    (tmp_path / "foreign.json").write_text('{"format": "something else"}')
    with pytest.raises(cinet.Error, match="foreign.json"):
        cinet.LDA.load(tmp_path / "foreign.json")


def test_the_gil_is_released_while_sampling(corpus):
    lda = cinet.LDA(20, seed=1)
    lda.add_scenes(corpus)
    worker = threading.Thread(target=lda.fit, args=(3000,))
    ticks = 0
    worker.start()
    started = time.perf_counter()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    seconds = time.perf_counter() - started
    assert lda.sweeps == 3000
    # With the GIL held, this thread would not run at all until the fit returned.
    assert seconds > 0.1 and ticks > 20, (seconds, ticks)


def test_a_model_busy_in_another_thread_says_so(corpus):
    lda = cinet.LDA(20, seed=1)
    lda.add_scenes(corpus)
    worker = threading.Thread(target=lda.fit, args=(3000,))
    worker.start()
    busy = False
    while worker.is_alive() and not busy:
        try:
            lda.phi
        except RuntimeError as e:
            busy = "borrowed" in str(e)
        except cinet.Error:
            pass  # the fit has not started: not fitted yet
        time.sleep(0.001)
    worker.join()
    assert busy
    assert lda.phi.shape[0] == 20


def test_ctrl_c_stops_a_fit_between_sweeps_and_the_model_goes_on(corpus):
    lda = cinet.LDA(20, seed=1)
    lda.add_scenes(corpus)
    timer = threading.Timer(0.2, _thread.interrupt_main)
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        lda.fit(10**6)
    timer.join()
    done = lda.sweeps
    assert 0 < done < 10**6 and done % 10 == 0
    lda.fit(50 - done % 50)
    whole = cinet.LDA(20, seed=1)
    whole.add_scenes(corpus)
    whole.fit(lda.sweeps)
    assert np.array_equal(lda.phi, whole.phi)
