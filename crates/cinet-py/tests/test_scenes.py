"""Scene files as the CLI reads them (labels, {label, score}, vision_msgs),
bad lines named by their number, and cinet.synth as `cinet synth`."""

import json
from pathlib import Path

import numpy as np
import pytest

import cinet


def write(path: Path, *lines: str) -> Path:
    path.write_text("".join(line + "\n" for line in lines))
    return path


def test_a_bad_line_raises_with_its_line_number(tmp_path):
    path = write(tmp_path / "bad.jsonl", '{"objects": ["cup"]}', "", '{"objects": 3}')
    with pytest.raises(cinet.SceneError) as caught:
        cinet.read_scenes(path)
    e = caught.value
    assert e.line == 3 and e.file == str(path)
    assert str(e).startswith(f"{path}:3: ") and e.problem in str(e)
    for load in (cinet.LDA(2).add_scenes, cinet.ContextModel().estimate):
        with pytest.raises(cinet.SceneError, match=":3: "):
            load(path)
    with pytest.raises(cinet.SceneError, match=":1: "):
        cinet.read_scenes(write(tmp_path / "broken.jsonl", "{not json"))


def test_a_failed_read_adds_nothing(tmp_path):
    lda = cinet.LDA(2)
    lda.add_scenes([["cup", "plate"]])
    with pytest.raises(cinet.SceneError):
        lda.add_scenes(write(tmp_path / "bad.jsonl", '{"objects": ["fork"]}', "[]"))
    assert (lda.scenes, lda.objects) == (1, ["cup", "plate"])


def test_the_detection_shapes_the_cli_reads(tmp_path):
    detection = {"results": [{"hypothesis": {"class_id": "chair", "score": 0.4}},
                             {"hypothesis": {"class_id": "sofa", "score": 0.9}}]}
    path = write(
        tmp_path / "shapes.jsonl",
        '{"objects": ["cup", "plate"]}',
        '{"objects": [{"label": "cup", "score": 0.9}, {"label": "ghost", "score": 0.1}, "fork"]}',
        json.dumps({"detections": [detection]}),
    )
    assert cinet.read_scenes(path) == [["cup", "plate"], ["cup", "ghost", "fork"], ["sofa"]]
    assert cinet.read_scenes(path, min_score=0.5)[1] == ["cup", "fork"]
    msgs = write(tmp_path / "msgs.jsonl", json.dumps({"detections": [detection, detection]}))
    assert cinet.read_scenes(msgs, format="vision-msgs") == [["sofa", "sofa"]]
    nested = write(tmp_path / "nested.jsonl", '{"perception": {"seen": ["bed"]}}')
    assert cinet.read_scenes(nested, objects_field="perception.seen") == [["bed"]]
    with pytest.raises(cinet.Error, match="format"):
        cinet.read_scenes(path, format="xml")


def test_synth_is_the_clis(cli, tmp_path):
    out = tmp_path / "cli.jsonl"
    cli("synth", "--contexts", 3, "--scenes", 50, "--objects", 40, "--scene-size", 20,
        "--seed", 9, "--out", out)
    scenes, truth = cinet.synth(3, 50, objects=40, scene_size=20, seed=9)
    assert scenes == cinet.read_scenes(out)
    want = json.loads(Path(str(out) + ".truth.json").read_text())
    assert truth["objects"] == want["objects"] and truth["k"] == 3
    assert np.array_equal(truth["phi"], np.array(want["phi"]))
    assert truth["phi"].shape == (3, 40) and truth["theta"].shape == (50, 3)
    mine = tmp_path / "py.jsonl"
    cinet.synth(3, 50, objects=40, scene_size=20, seed=9, out=mine)
    assert mine.read_bytes() == out.read_bytes()
    assert Path(str(mine) + ".truth.json").read_bytes() == Path(str(out) + ".truth.json").read_bytes()


def test_synth_refuses_what_the_cli_refuses():
    with pytest.raises(cinet.Error, match="whole number"):
        cinet.synth(2, 5, scene_size=2.5)
    with pytest.raises(cinet.Error, match="contexts x objects"):
        cinet.synth(4000, 5, objects=10**6)
    with pytest.raises(cinet.Error, match="contexts"):
        cinet.synth(0, 5)
