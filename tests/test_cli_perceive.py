"""`pose2drone perceive` end to end on real photos, and its clear errors."""

from __future__ import annotations

import json
import shutil

from conftest import DATA
from pose2drone.cli import main


def photo_folder(tmp_path):
    folder = tmp_path / "photos"
    folder.mkdir()
    shutil.copy(DATA / "faces" / "two_people.jpg", folder / "a.jpg")
    shutil.copy(DATA / "faces" / "obama.jpg", folder / "b.jpg")
    (folder / "c.jpg").write_bytes(b"not a jpeg")
    return folder


def test_json_lines_per_photo_with_people_views_and_joints(tmp_path, capsys):
    folder = photo_folder(tmp_path)
    assert main(["perceive", str(folder), "--json", "--annotate", str(tmp_path / "out")]) == 0
    records = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [r["source"].rsplit("/", 1)[-1] for r in records] == ["a.jpg", "b.jpg"]
    assert [len(r["people"]) for r in records] == [2, 1]
    person = records[1]["people"][0]
    assert person["view"] == "Front"
    assert len(person["joints"]) == 18 and person["joints"]["nose"] is not None
    assert person["joints"]["r_ankle"] is None  # a portrait: the feet are out of the frame
    assert len(list((tmp_path / "out").glob("*.jpg"))) == 2


def test_text_output_names_each_photo(tmp_path, capsys):
    assert main(["perceive", str(photo_folder(tmp_path))]) == 0
    captured = capsys.readouterr()
    assert "a.jpg: 2 people" in captured.out and "b.jpg: 1 person" in captured.out
    assert "1 unreadable" in captured.err


def test_unknown_source_is_one_clear_error(tmp_path, capsys):
    assert main(["perceive", str(tmp_path / "nothing-here")]) == 2
    assert "no such source" in capsys.readouterr().err


def test_missing_models_name_the_fetch_command(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("POSE2DRONE_MODELS", str(tmp_path / "empty"))
    assert main(["perceive", str(DATA / "faces" / "obama.jpg")]) == 2
    assert "pose2drone models fetch" in capsys.readouterr().err


def test_each_person_comes_with_arm_states_and_the_gesture_they_form(capsys):
    photos = DATA / "gestures" / "video"  # three photos of Up
    assert main(["perceive", str(photos), "--json"]) == 0
    people = [p for line in capsys.readouterr().out.splitlines() for p in json.loads(line)["people"]]
    assert len(people) == 3
    assert all(p["arms"] == {"right": "forearm_up", "left": "forearm_up"} and p["gesture"] == "Up" for p in people)
    assert main(["perceive", str(photos), "--max-frames", "1"]) == 0
    captured = capsys.readouterr()
    assert "right arm forearm_up, left arm forearm_up, gesture Up" in captured.out
    assert captured.err.splitlines()[-1].startswith("1 frame; detector ran on 1,")


def test_an_empty_folder_is_an_error_not_zero_frames(tmp_path, capsys):
    assert main(["perceive", str(tmp_path)]) == 2
    [line] = capsys.readouterr().err.splitlines()
    assert f"{tmp_path} holds no images" in line
