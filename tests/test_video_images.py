"""Still photos: a folder (sorted, unreadable files skipped and counted) or a single file."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from h264_stream import gesture_photo_paths
from pose2drone.video import ImageSource, SourceError


def write(path: Path, image: np.ndarray) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    assert cv2.imwrite(str(path), image)
    return path


def test_folder_yields_readable_photos_in_order_and_counts_the_rest(tmp_path):
    photo = cv2.imread(str(gesture_photo_paths()[0]))
    write(tmp_path / "b.jpg", photo)
    write(tmp_path / "a" / "z.png", photo[:100, :100])
    (tmp_path / "c_corrupt.jpg").write_bytes(np.random.default_rng(0).bytes(5000))
    (tmp_path / "d_empty.png").write_bytes(b"")
    (tmp_path / "notes.txt").write_text("not an image")
    with ImageSource(tmp_path) as source:
        assert source.independent_frames and not source.live
        assert [p.relative_to(tmp_path).as_posix() for p in source.paths] == [
            "a/z.png", "b.jpg", "c_corrupt.jpg", "d_empty.png"
        ]
        frames = list(source)
        stats = source.stats()
    assert [f.index for f in frames] == [0, 1]
    assert frames[0].image.shape == (100, 100, 3)
    assert np.array_equal(frames[0].image, photo[:100, :100])  # PNG: lossless
    assert frames[1].image.shape == photo.shape
    assert stats.files_unreadable == 2 and stats.frames_delivered == 2 and stats.ended


def test_empty_folder_is_an_empty_result(tmp_path):
    with ImageSource(tmp_path) as source:
        assert source.ended
        assert source.read() is None
        assert list(source) == []


def test_blank_tiny_and_grey_images_pass_through(tmp_path):
    blank = np.zeros((720, 960, 3), dtype=np.uint8)
    tiny = np.array([[[1, 2, 3], [4, 5, 6]]], dtype=np.uint8)  # 1×2 pixels
    grey = np.arange(12, dtype=np.uint8).reshape(3, 4)
    for name, img in {"1_blank.png": blank, "2_tiny.png": tiny, "3_grey.png": grey}.items():
        write(tmp_path / name, img)
    frames = list(ImageSource(tmp_path))
    assert np.array_equal(frames[0].image, blank)
    assert np.array_equal(frames[1].image, tiny)
    assert frames[2].image.shape == (3, 4, 3)
    assert all(np.array_equal(frames[2].image[..., c], grey) for c in range(3))


def test_single_image_file(tmp_path):
    path = write(tmp_path / "one.png", np.full((4, 4, 3), 7, dtype=np.uint8))
    frames = list(ImageSource(path))
    assert len(frames) == 1 and int(frames[0].image.max()) == 7


def test_the_shared_gesture_photos_all_read():
    paths = gesture_photo_paths()
    source = ImageSource(paths[0].parents[1])
    frames = list(source)
    assert len(frames) == len(paths) > 0
    assert source.stats().files_unreadable == 0
    assert all(f.image.ndim == 3 and f.image.shape[2] == 3 for f in frames)


def test_not_an_image_nor_a_folder_is_a_clear_error(tmp_path):
    (tmp_path / "clip.txt").write_text("x")
    with pytest.raises(SourceError, match="neither a folder nor an image"):
        ImageSource(tmp_path / "clip.txt")
    with pytest.raises(SourceError):
        ImageSource(tmp_path / "missing")
