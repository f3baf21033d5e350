"""Identity on real photos: register obama from one photo with the CLI, then find him again."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import DATA, read_image
from pose2drone.cli import main
from pose2drone.config import IdentityConfig
from pose2drone.perception.identity.face import FaceEmbedder
from pose2drone.perception.identity.head_box import face_box
from pose2drone.perception.identity.templates import ENV_PATH, load_templates
from pose2drone.perception.identity.tracker import UserTracker
from pose2drone.types import Frame, IdentityState

# Where Obama's face is (the tip of his nose, read off the photos by eye) and where the other
# person's is: the user's head box must hold the first and not the second.
FACES = {
    "two_people.jpg": ((303, 140), (882, 165)),
    "obama_and_biden.jpg": ((1233, 500), (866, 530)),
}


@pytest.fixture(scope="module")
def embedder() -> FaceEmbedder:
    return FaceEmbedder()


@pytest.fixture(scope="module")
def pose(pose_estimator_factory):
    return pose_estimator_factory()


@pytest.fixture(scope="module")
def obama(tmp_path_factory, monkeypatch_module):
    path = tmp_path_factory.mktemp("users") / "users.json"
    monkeypatch_module.setenv(ENV_PATH, str(path))
    assert main(["register", "obama", "--images", str(DATA / "faces" / "obama.jpg"), "--height-cm", "185"]) == 0
    return load_templates(path)


@pytest.fixture(scope="module")
def monkeypatch_module():
    with pytest.MonkeyPatch.context() as patch:
        yield patch


def _user_in(photo: str, pose, templates, embedder):
    image = read_image(f"faces/{photo}")
    pose.reset()
    skeletons = pose.estimate(Frame(image, 0.0, 0))
    tracker = UserTracker(IdentityConfig(max_embeddings_per_frame=len(skeletons)), templates, embedder)
    return tracker.update(Frame(image, 0.0, 0), skeletons), skeletons


def test_register_stores_one_template_with_the_height(obama):
    assert obama.names == ("obama",)
    assert obama.users["obama"].shape == (1, 128)
    assert obama.heights_cm == {"obama": 185.0}


def test_obama_matches_himself_in_another_photo(obama, pose, embedder):
    user, _ = _user_in("obama2.jpg", pose, obama, embedder)
    assert user is not None and user.name == "obama" and user.state is IdentityState.MATCHED
    assert 0.5 < user.confidence <= 1.0


def test_biden_is_not_obama(obama, pose, embedder):
    user, skeletons = _user_in("biden.jpg", pose, obama, embedder)
    assert len(skeletons) == 1
    assert user is None


@pytest.mark.parametrize("photo", sorted(FACES))
def test_obama_is_selected_among_two(photo, obama, pose, embedder):
    user, skeletons = _user_in(photo, pose, obama, embedder)
    assert len(skeletons) >= 2
    assert user is not None and user.state is IdentityState.MATCHED
    (ox, oy), (bx, by) = FACES[photo]
    box = user.head_box
    assert box.x0 <= ox <= box.x1 and box.y0 <= oy <= box.y1
    assert not (box.x0 <= bx <= box.x1 and box.y0 <= by <= box.y1)


def test_a_face_cut_off_by_the_frame_gives_no_square(pose):
    image = read_image("faces/obama.jpg")
    pose.reset()
    (skeleton,) = pose.estimate(Frame(image, 0.0, 0))
    assert face_box(skeleton, image.shape[1], image.shape[0], 24) is not None
    nose_x = int(skeleton.xy[0, 0])
    assert face_box(skeleton, nose_x, image.shape[0], 24) is None


def test_embedder_refuses_an_empty_square(embedder):
    from pose2drone.types import Box

    image = np.zeros((100, 100, 3), np.uint8)
    assert embedder.embed(image, Box(10, 10, 10, 40)) is None
