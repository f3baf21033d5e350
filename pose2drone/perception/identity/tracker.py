"""UserTracker: the registered user among all people in the frame, frame after frame.

The face embedding is costly, so it runs only when needed: on a new track, on the user's track
once its match is older than `recheck_frames`, and on a face that did not match after
`retry_frames`. Between embeddings the user is followed by the pose tracker's id; when that id is
lost (or jumps to somebody else), the paper's rule takes the head box nearest the last one.
Nobody registered: the largest person stands in (state FALLBACK), for demos.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from pose2drone.config import IdentityConfig
from pose2drone.perception.identity.face import Embedder
from pose2drone.perception.identity.head_box import face_box, head_box
from pose2drone.perception.identity.templates import Templates
from pose2drone.types import Box, Frame, IdentityState, Skeleton, User

log = logging.getLogger(__name__)


@dataclass
class _Track:
    """What is known of one pose track's identity."""

    box: Box
    name: str | None = None  # the registered user whose face this track showed
    matched_at: int | None = None
    match_distance: float = math.nan
    checked_at: int | None = None  # the last embedding of this track's face
    last_check_matched: bool = False
    stranger: bool = False  # its face was seen, matched nobody, and it never matched


@dataclass(frozen=True)
class _Person:
    skeleton: Skeleton
    head: Box
    face: Box | None


def _centre_distance(a: Box, b: Box) -> float:
    return float(np.hypot(a.center[0] - b.center[0], a.center[1] - b.center[1]))


def _near_and_alike(last: Box, now: Box, widths: float, size_ratio: float) -> bool:
    """Could `now` be the head of `last` a moment later: within `widths` of it, of a like size?"""
    ratio = max(now.height, last.height) / min(now.height, last.height)
    return _centre_distance(last, now) <= widths * last.width and ratio <= size_ratio


def _body_area(skeleton: Skeleton) -> float:
    seen = skeleton.xy[skeleton.confidence > 0]
    return float(np.prod(np.ptp(seen, axis=0))) if len(seen) >= 2 else 0.0


class UserTracker:
    """`update(frame, skeletons) -> User | None`; None when the user is not in view."""

    def __init__(self, config: IdentityConfig, templates: Templates, embedder: Embedder | None) -> None:
        if templates.names and embedder is None:
            raise ValueError("an embedder is needed to recognise registered users")
        self._config = config
        self._templates = templates
        self._embedder = embedder
        self._target = config.user or None
        self._tracks: dict[int, _Track] = {}
        self._frame = 0
        self._user_track: int | None = None
        self._last_user_box: Box | None = None
        self._last_user_frame = 0
        self._match_confidence = 0.0
        self._match_frame: int | None = None
        self._fallback_announced = False
        self.embeddings_run = 0

    def update(self, frame: Frame, skeletons: list[Skeleton]) -> User | None:
        self._frame += 1
        people = self._people(frame, skeletons)
        if not self._templates.names:
            return self._fallback(people)
        self._refresh_tracks(people)
        for track_id in self._due_for_embedding(people):
            self._check_face(frame.image, track_id, people[track_id])
        chosen = self._choose(people)
        if chosen is None:
            return None
        track_id, state, confidence = chosen
        person = people[track_id]
        self._user_track = track_id
        self._last_user_box = person.head
        self._last_user_frame = self._frame
        return User(person.skeleton, person.head, self._target or "", state, confidence)

    def _people(self, frame: Frame, skeletons: list[Skeleton]) -> dict[int, _Person]:
        """Everyone with a head box, by track id (an untracked skeleton gets a one-frame id)."""
        people: dict[int, _Person] = {}
        for k, skeleton in enumerate(skeletons):
            head = head_box(skeleton, self._config.head_box_margin)
            if head is None:
                continue
            track_id = skeleton.track_id if skeleton.track_id >= 0 and skeleton.track_id not in people else -1 - k
            face = face_box(skeleton, frame.width, frame.height, self._config.min_face_px)
            people[track_id] = _Person(skeleton, head, face)
        return people

    def _fallback(self, people: dict[int, _Person]) -> User | None:
        if not self._fallback_announced:
            log.warning("no user registered: following the largest person (pose2drone register NAME)")
            self._fallback_announced = True
        if not people:
            return None
        person = max(people.values(), key=lambda p: _body_area(p.skeleton))
        return User(person.skeleton, person.head, "", IdentityState.FALLBACK, 0.0)

    def _refresh_tracks(self, people: dict[int, _Person]) -> None:
        """Forget vanished tracks (the pose tracker may give their ids to newcomers) and one-frame
        ids; a track whose head jumped is somebody new (an id swap)."""
        self._tracks = {tid: t for tid, t in self._tracks.items() if tid in people and tid >= 0}
        if self._user_track is not None and (self._user_track < 0 or self._user_track not in people):
            self._user_track = None
        for track_id, person in people.items():
            track = self._tracks.get(track_id)
            if track is not None and not _near_and_alike(track.box, person.head, self._config.jump_widths,
                                                         self._config.same_size_ratio):
                log.debug("track %d jumped: identity forgotten", track_id)
                track = None
                if track_id == self._user_track:
                    self._user_track = None
            if track is None:
                self._tracks[track_id] = track = _Track(person.head)
            track.box = person.head

    def _due_for_embedding(self, people: dict[int, _Person]) -> list[int]:
        """Tracks whose face to read this frame, most needed first, at most the per-frame budget."""
        ranked = []
        for track_id, track in self._tracks.items():
            need = self._embedding_need(track_id, track) if people[track_id].face is not None else None
            if need is not None:
                ranked.append((need, -people[track_id].head.area, track_id))
        return [track_id for _, _, track_id in sorted(ranked)[: self._config.max_embeddings_per_frame]]

    def _embedding_need(self, track_id: int, track: _Track) -> int | None:
        """How urgently a visible face is to be read (lower first); None: not now."""
        c = self._config
        if track.checked_at is None:
            return 0  # a new face
        age = self._frame - track.checked_at
        if track_id == self._user_track:
            return 1 if age >= (c.recheck_frames if track.last_check_matched else c.retry_frames) else None
        if self._user_track is None:  # the user is lost: look at the others again
            return 2 if age >= (c.recheck_frames if track.stranger else c.retry_frames) else None
        return None

    def _check_face(self, image: np.ndarray, track_id: int, person: _Person) -> None:
        assert self._embedder is not None and person.face is not None
        track = self._tracks[track_id]
        track.checked_at = self._frame
        embedding = self._embedder.embed(image, person.face)
        self.embeddings_run += 1
        if embedding is None:
            track.last_check_matched = False
            return
        name, d = self._templates.best_match(embedding)
        matched = name is not None and d <= self._config.match_threshold and (self._target in (None, name))
        track.last_check_matched = matched
        if matched:
            self._target = name
            track.name, track.matched_at, track.match_distance, track.stranger = name, self._frame, d, False
        elif track.name is None:
            # A face that matched before keeps its name through a blurred or turned frame.
            track.stranger = True

    def _choose(self, people: dict[int, _Person]) -> tuple[int, IdentityState, float] | None:
        named = [tid for tid, t in self._tracks.items() if t.name is not None and t.name == self._target]
        if named:
            track_id = max(named, key=lambda tid: (self._tracks[tid].matched_at or 0, -self._tracks[tid].match_distance))
            track = self._tracks[track_id]
            if track.last_check_matched and people[track_id].face is not None:
                self._match_confidence = 1.0 - 0.5 * track.match_distance / self._config.match_threshold
                self._match_frame = self._frame
                return track_id, IdentityState.MATCHED, self._match_confidence
            return track_id, IdentityState.TRACKED, self._tracked_confidence()
        followed = self._user_track
        if followed is not None and followed in self._tracks and not self._tracks[followed].stranger:
            return followed, IdentityState.TRACKED, self._tracked_confidence()
        nearest = self._nearest_to_last_user(people)
        if nearest is None:
            return None
        return nearest, IdentityState.TRACKED, self._tracked_confidence()

    def _nearest_to_last_user(self, people: dict[int, _Person]) -> int | None:
        """The paper's rule: the head box closest to the user's last one, if near, alike and recent."""
        last = self._last_user_box
        if last is None or self._frame - self._last_user_frame > self._config.forget_frames:
            return None
        c = self._config
        candidates = [tid for tid, t in self._tracks.items() if not t.stranger and t.name in (None, self._target)
                      and _near_and_alike(last, people[tid].head, c.reacquire_widths, c.same_size_ratio)]
        return min(candidates, key=lambda tid: _centre_distance(people[tid].head, last), default=None)

    def _tracked_confidence(self) -> float:
        """The last face match's confidence, halving every tracked_half_life_frames since (0: never matched)."""
        if self._match_frame is None:
            return 0.0
        since = self._frame - self._match_frame
        return self._match_confidence * 0.5 ** (since / self._config.tracked_half_life_frames)
