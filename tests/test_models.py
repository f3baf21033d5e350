"""Model cache: verified files only, a clear line naming the fetch command otherwise."""

from __future__ import annotations

import zipfile

import pytest

from pose2drone.perception import models
from pose2drone.perception.models import (MODEL_FILES, POSE_DETECTOR, ModelError, extract_models,
                                          load_model_bytes, model_status)


def _wheel(path, contents: dict[str, bytes]):
    with zipfile.ZipFile(path, "w") as archive:
        for member, data in contents.items():
            archive.writestr(member, data)
    return path


def test_status_and_load_of_an_empty_cache(tmp_path):
    assert set(model_status(tmp_path).values()) == {"missing"}
    with pytest.raises(ModelError, match="pose2drone models fetch"):
        load_model_bytes(POSE_DETECTOR, tmp_path)


def test_half_written_model_is_corrupt(tmp_path):
    good = load_model_bytes(POSE_DETECTOR)
    (tmp_path / POSE_DETECTOR.name).write_bytes(good[: len(good) // 2])
    assert model_status(tmp_path)[POSE_DETECTOR.name] == "corrupt"
    with pytest.raises(ModelError, match="corrupt.*pose2drone models fetch"):
        load_model_bytes(POSE_DETECTOR, tmp_path)


def test_extract_takes_verified_models_out_of_a_wheel(tmp_path):
    wheel = _wheel(tmp_path / "mp.whl", {m.member: load_model_bytes(m) for m in MODEL_FILES})
    extract_models(wheel, tmp_path / "cache")
    assert set(model_status(tmp_path / "cache").values()) == {"ok"}


def test_extract_refuses_tampered_or_foreign_wheels(tmp_path):
    tampered = _wheel(tmp_path / "bad.whl", {m.member: b"not a model" for m in MODEL_FILES})
    with pytest.raises(ModelError, match="unexpected SHA-256"):
        extract_models(tampered, tmp_path / "cache")
    assert not (tmp_path / "cache" / POSE_DETECTOR.name).exists()
    with pytest.raises(ModelError, match="not a mediapipe wheel"):
        extract_models(_wheel(tmp_path / "other.whl", {"x.txt": b"x"}), tmp_path / "cache")


def test_models_dir_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("POSE2DRONE_MODELS", str(tmp_path))
    assert models.models_dir() == tmp_path


def test_fetch_skips_the_download_when_the_cache_is_valid(tmp_path, monkeypatch):
    extract_models(_wheel(tmp_path / "mp.whl", {m.member: load_model_bytes(m) for m in MODEL_FILES}), tmp_path)
    monkeypatch.setattr(models.subprocess, "run", lambda *a, **k: pytest.fail("must not download"))
    assert models.fetch_models(tmp_path) == tmp_path


def test_fetch_reports_a_failed_download(tmp_path, monkeypatch):
    class Failed:
        returncode, stderr = 1, "ERROR: no such version"

    monkeypatch.setattr(models.subprocess, "run", lambda *a, **k: Failed())
    with pytest.raises(ModelError, match="no such version"):
        models.fetch_models(tmp_path)


def test_status_command_says_what_is_there(tmp_path, monkeypatch, capsys):
    from pose2drone.cli import main

    assert main(["models", "status"]) == 0
    assert capsys.readouterr().out.count(": ok") == 2
    monkeypatch.setenv("POSE2DRONE_MODELS", str(tmp_path))
    assert main(["models", "status"]) == 1
    assert capsys.readouterr().out.count(": missing") == 2
