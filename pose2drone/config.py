"""One config tree of dataclasses, loaded from TOML. Every value has a rule its table checks when
it is made; the paper's thresholds carry the paper's defaults, tagged with where the paper gives them."""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import tomllib
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pose2drone.config_fields import (ANGLES, ASCENDING_ANGLES, BELOW_ONE, EXISTING_FILE_OR_EMPTY, EXISTING_FILES, FRACTION, INCREASING,
                                      NOT_NEGATIVE, PART, PORT, PORT_OR_ANY, POSITIVE, RULE, Rule, at_least, between,
                                      one_of, setting)
from pose2drone.errors import UserError
from pose2drone.wording import noun


class ConfigError(UserError, ValueError):
    """A config file or value that cannot be used; the message starts with the key."""


class InvalidValue(ConfigError):
    """One key whose value breaks its rule: `[table] key = value: what it must be`; the table is
    named by overlay(), which knows where in the tree the key sits."""

    def __init__(self, key: str, value: Any, problem: str, table: str = "") -> None:
        self.key, self.value, self.problem, self.table = key, value, problem, table
        super().__init__(f"{f'[{table}] ' if table else ''}{key} = {shown(value)}: {problem}")

    def within(self, table: str) -> InvalidValue:
        return InvalidValue(self.key, self.value, self.problem, table)


def shown(value: Any) -> str:
    """A value as TOML writes it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(shown(v) for v in value) + "]"
    return repr(value)


class Section:
    """Base of every config table: making one checks each value (finite numbers, then its field's
    rule), then `check()`, the rules between keys of the table."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            if value is None or dataclasses.is_dataclass(value):
                continue
            items = value if isinstance(value, tuple) else (value,)
            if any(isinstance(v, float) and not math.isfinite(v) for v in items):
                raise InvalidValue(f.name, value, "must be a finite number")
            rule = f.metadata.get(RULE)
            if rule is not None and not rule.accepts(value):
                raise InvalidValue(f.name, value, rule.says)
        self.check()

    def check(self) -> None:
        """Rules between this table's keys; each raises InvalidValue naming the first key it reads."""


@dataclass(frozen=True)
class PoseConfig(Section):
    num_threads: int = setting(2, at_least(1))
    max_people: int = setting(4, at_least(1))
    # The detector runs on a tracked scene only every K frames to find newcomers.
    detect_every: int = setting(10, at_least(1))
    detection_min_score: float = setting(0.5, FRACTION)
    # Far-away people: besides the whole frame the detector sweeps square tiles of this fraction of
    # the frame's short side (all of them on a new scene; while tracking, the whole frame and one
    # tile take turns, one per search).
    detection_tile_fraction: float = setting(0.6, PART)
    detection_tile_overlap: float = setting(0.25, BELOW_ONE)
    nms_iou: float = setting(0.3, FRACTION)
    # Landmark model's pose-presence flag under which a track is dropped.
    presence_min: float = setting(0.5, FRACTION)
    # A newcomer needs more: in the tiles the detector also fires on chairs and clutter, which
    # the landmark model half believes. A new track must score this high in the landmark model
    # and pass a second look: the detector on its own ROI, upright and filling the input, must
    # score it at least this (real people 0.75-0.99 there, clutter 0-0.6). Once tracked, a
    # person keeps the track on the presence flag alone.
    newcomer_min_presence: float = setting(0.9, FRACTION)
    newcomer_min_second_look: float = setting(0.7, FRACTION)
    # A BlazePose point counts as seen above this visibility score. Lower than BlazePose's own 0.5:
    # a wrist in front of the chest (arms crossed) scores about 0.5 yet is placed well.
    joint_min_visibility: float = setting(0.3, FRACTION)
    # Two candidates whose shoulder and hip centres lie within this many torso lengths are one person.
    same_person_tolerance: float = setting(0.35, POSITIVE)
    # ROI enlargement around the alignment circle, as BlazePose's graphs do.
    roi_scale: float = setting(1.25, POSITIVE)


@dataclass(frozen=True)
class ViewConfig(Section):
    # Side if shoulder width d(2,5) <= gamma * nose-to-neck d(0,1) (the paper's γ).
    gamma: float = setting(0.5, POSITIVE, paper="view rule, γ")


@dataclass(frozen=True)
class VideoConfig(Section):
    tello_video_port: int = setting(11111, PORT_OR_ANY)
    tello_video_host: str = "0.0.0.0"
    # A source that produced no frame for this long reports itself stalled.
    stall_timeout_s: float = setting(1.0, POSITIVE)
    # The Tello sends its H.264 in datagrams of this size; a shorter one ends a chunk run and a
    # longer one is not from the drone, so it is dropped and counted.
    tello_datagram_bytes: int = setting(1460, POSITIVE)
    # Stream bytes without a decodable picture after which the decoder starts afresh (a noise
    # flood must not grow memory); a 960x720 keyframe is about 20-150 kB.
    tello_max_pending_bytes: int = setting(2_000_000, POSITIVE)
    # Kernel receive buffer, so a decode hiccup does not overflow the socket.
    tello_socket_buffer_bytes: int = setting(4 * 1024 * 1024, POSITIVE)


@dataclass(frozen=True)
class CameraProfile(Section):
    """A camera at its native frame size (square pixels, principal point at the centre). A frame of
    another size is the same camera scaled: the focal length in pixels follows the frame width."""

    width_px: int = setting(960, at_least(1))
    height_px: int = setting(720, at_least(1))
    diagonal_fov_deg: float = setting(82.6, Rule(lambda v: 0 < v < 180, "must be > 0 and < 180", 180))


# The Tello's 5 MP camera streams 960×720 (4:3) at 82.6° diagonal (DJI's Tello specs).
TELLO_CAMERA = CameraProfile(960, 720, 82.6)
# A generic USB webcam at 640×480 (4:3): the Logitech C920/C922, the common one, is specified at
# 78° diagonal (Logitech's spec sheets); others of its class state 68-78°.
WEBCAM_CAMERA = CameraProfile(640, 480, 78.0)
CAMERA_PROFILES = ("tello", "webcam")


@dataclass(frozen=True)
class CameraConfig(Section):
    """The camera the frames come from (geometry/camera.py), for distance, the follower's bearing
    and the simulator alike."""

    # "auto": by the source, the webcam's for webcam:N, the Tello's for the Tello, the simulator
    # and recordings (taken with the drone); or "tello" / "webcam" for every source.
    profile: str = setting("auto", one_of("auto", *CAMERA_PROFILES))
    tello: CameraProfile = field(default_factory=lambda: TELLO_CAMERA)
    webcam: CameraProfile = field(default_factory=lambda: WEBCAM_CAMERA)

    def for_source(self, kind: str) -> CameraProfile:
        """The camera behind a source of this kind ("webcam", "tello", "sim", "recording")."""
        name = self.profile if self.profile != "auto" else ("webcam" if kind == "webcam" else "tello")
        return getattr(self, name)


@dataclass(frozen=True)
class TelloConfig(Section):
    """Tello SDK 2.0 over UDP (bridges/tello_udp.py); calibration of the full scales: sitl_configs/README.md."""

    host: str = "192.168.10.1"
    command_port: int = setting(8889, PORT)
    # Where our command socket binds; 0 = any free port (the Tello answers to the sender's port).
    local_host: str = "0.0.0.0"
    local_command_port: int = setting(0, PORT_OR_ANY)
    # The Tello always sends its state to port 8890 of the client that sent `command`.
    state_port: int = setting(8890, PORT_OR_ANY)
    # Per-command reply timeouts as djitellopy's: a longer wait makes late replies rare.
    command_timeout_s: float = setting(7.0, POSITIVE)
    # takeoff/land answer only when done, which takes seconds on a real drone.
    motion_timeout_s: float = setting(20.0, POSITIVE)
    retries: int = setting(3, NOT_NEGATIVE)
    # Quiet time on the wire before a command (after an rc datagram or another command): a Tello
    # does not answer commands that close together (djitellopy spaces them 0.1 s).
    command_gap_s: float = setting(0.1, NOT_NEGATIVE)
    # The SDK-mode handshake: a Tello in reach answers it at once, so a short wait per try tells
    # "no Tello here" (not on its Wi-Fi) in seconds rather than half a minute.
    connect_timeout_s: float = setting(2.0, POSITIVE)
    # State silent this long = link lost (the Tello sends it at about 10 Hz).
    link_timeout_s: float = setting(1.0, POSITIVE)
    rc_rate_hz: float = setting(20.0, POSITIVE)
    # The Tello lands itself after 15 s without a command; we send one well before that.
    keepalive_s: float = setting(5.0, POSITIVE)
    emergency_repeats: int = setting(3, at_least(1))
    stream_video: bool = True
    # Speed at rc ±100 on each axis (m/s, deg/s), written by `pose2drone calibrate --backend tello`.
    full_scale_horizontal_mps: float = setting(1.0, POSITIVE)
    full_scale_vertical_mps: float = setting(1.0, POSITIVE)
    full_scale_yaw_dps: float = setting(100.0, POSITIVE)
    # Until calibrated (calibrated_on set), every stick is clamped to ±rc_limit: the full scales
    # above are guesses and a Tello's full stick may be several times faster than they say.
    rc_limit: int = setting(40, between(1, 100))
    calibrated_on: str = ""  # the date of the calibration, YYYY-MM-DD
    calibrated_serial: str = ""  # the serial number (`sn?`) of the Tello it was measured on

    @property
    def calibrated(self) -> bool:
        return bool(self.calibrated_on)


@dataclass(frozen=True)
class MavlinkConfig(Section):
    """MAVLink offboard / GUIDED velocity control (bridges/mavlink.py); SITL notes in sitl_configs/."""

    connect: str = "udpin:0.0.0.0:14540"
    baud: int = setting(57600, POSITIVE)
    # We speak as an onboard computer (MAV_COMP_ID_ONBOARD_COMPUTER) of system 245.
    source_system: int = setting(245, between(1, 255))
    source_component: int = setting(191, between(0, 255))
    heartbeat_hz: float = setting(1.0, POSITIVE)
    # Whose mode numbers the vehicle speaks. "auto": its heartbeat says (PX4 or ArduPilot); "px4" /
    # "ardupilot" also fly a vehicle whose heartbeat names MAV_AUTOPILOT_GENERIC, as MAVSDK's
    # server plugins (which speak PX4's modes) and some simulators do.
    autopilot: str = setting("auto", one_of("auto", "px4", "ardupilot"))
    setpoint_rate_hz: float = setting(20.0, POSITIVE)
    # The link counts as lost once link_missed_heartbeats heartbeats in a row are missing at the
    # vehicle's own measured rate (plus half a period for jitter), and never sooner than
    # link_timeout_s: 3.5 s at PX4's and ArduPilot's 1 Hz, as QGroundControl judges it (3.5 s) and
    # within PX4/QGC practice of 3-5 s; one or two lost heartbeats never read as a lost link.
    link_timeout_s: float = setting(3.0, POSITIVE)
    link_missed_heartbeats: int = setting(3, POSITIVE)
    connect_timeout_s: float = setting(10.0, POSITIVE)
    ack_timeout_s: float = setting(1.0, POSITIVE)
    retries: int = setting(3, NOT_NEGATIVE)
    takeoff_height_m: float = setting(1.5, POSITIVE)
    # How long takeoff / land may take before we call it failed.
    takeoff_timeout_s: float = setting(20.0, POSITIVE)
    land_timeout_s: float = setting(30.0, POSITIVE)
    # Zero setpoints streamed before asking PX4 for OFFBOARD: it engages only after more than a
    # second of setpoint stream at > 2 Hz (docs.px4.io, Offboard Mode), so this must exceed 1 s.
    offboard_prime_s: float = setting(1.5, Rule(lambda v: v > 1.0, "must be > 1: PX4 engages OFFBOARD only after "
                                                "more than a second of setpoints", 1.0))


@dataclass(frozen=True)
class GestureProfile(Section):
    """Arm-state rules, the paper's exact intervals (kept as the `paper` profile for Table II).

    Angles are unsigned (0..180°), so an interval (lo, hi) around 180° reads as "within 180 - lo
    of straight": the paper's (140, 220) is ±40° of a straight line.
    """

    straight_deg: tuple[float, ...] = setting((140.0, 220.0), ANGLES, paper="arm states, Straight")
    perpendicular_deg: tuple[float, ...] = setting((60.0, 120.0), ANGLES, paper="arm states, Perpendicular")
    # Over / Under need the upper point this many shoulder widths above the lower one.
    level_margin: float = setting(0.1, NOT_NEGATIVE)
    # A gesture needs the torso (neck over hips, when seen) within this of upright (180 = off).
    upright_max_tilt_deg: float = setting(180.0, between(0, 180))
    # Side gestures: the upper arm against the neck-to-hip direction.
    side_torso_deg: tuple[float, ...] = setting((60.0, 120.0), ANGLES, paper="side gestures")
    # Foreshortening: a limb pointing at the camera has no meaningful 2D angle (0 = off).
    # An arm state needs the upper arm at least this many shoulder widths long in the image,
    min_upper_arm_ratio: float = setting(0.0, NOT_NEGATIVE)
    # a frontal gesture a torso (neck to hips, when seen) at least this many shoulder widths,
    min_torso_ratio: float = setting(0.0, NOT_NEGATIVE)
    # a side gesture its arm (shoulder to wrist) at least this many nose-to-neck lengths.
    min_side_arm_ratio: float = setting(0.0, NOT_NEGATIVE)
    # forearm_up / forearm_down stand on an elbow held out to the side: the wrist at least this
    # many shoulder widths outside its shoulder (hands on hips or at the ear rest inside; None = off).
    min_hand_out: float | None = setting(None, NOT_NEGATIVE)
    # The same for a forearm up: a hand at the ear or behind the head rests inside the shoulder,
    # a forearm held up and leaning in does not (None = off).
    min_hand_up_out: float | None = setting(None, NOT_NEGATIVE)
    # A forearm within this of the image's plumb is plumb (None = off): held down from an elbow
    # bent square it needs its wrist only min_hand_up_out outside the shoulder (a hand on the hip
    # slants the forearm in to the waist); for a forearm up, see turned_max_upper_arm.
    plumb_forearm_deg: float | None = setting(None, between(0, 90))
    # A gesture is held: over the last hold_window_s no elbow or wrist may move faster than this
    # many body sizes (~ shoulder widths) per second against the shoulders: the box its path
    # stays in, each position averaged over hold_smoothing_s against pose noise, spans at most
    # this times hold_window_s. An arm waving or sweeping through a gesture's shape is not one
    # (None = off).
    max_hold_speed: float | None = setting(None, POSITIVE)
    hold_window_s: float = setting(0.65, POSITIVE)
    hold_smoothing_s: float = setting(0.2, POSITIVE)
    # The neck is the shoulders' midpoint: with one of the three unseen, take it from the other two
    # (a single dropped joint then costs no gesture).
    complete_shoulders: bool = False
    # An unseen nose stands at the eyes' midpoint (or the one eye seen): just above it and ahead
    # of the ears as it is, so the face's direction and the nose-to-neck scale still read.
    nose_from_eyes: bool = False
    # A forearm within this of straight up (down) in the image is forearm_up (_down) where the elbow
    # angle falls in neither class, forearm_down where it reads Straight, and forearm_up where the
    # upper arm reads hanging (None = off): an upper arm turned toward the camera swings up or
    # down in the image, and the elbow angle with it, while the forearm still shows where it goes.
    upright_forearm_deg: float | None = setting(None, between(0, 90))
    # An upper arm seen end-on still takes that state from an upright forearm at least this many
    # shoulder widths long (None = off): a bent arm whose upper arm points at the camera.
    end_on_min_forearm: float | None = setting(None, NOT_NEGATIVE)
    # Where the elbow angle reads Straight, a forearm plumb up is forearm up on an upper arm
    # shorter than this many shoulder widths (None = off): an upper arm held level toward a
    # camera below rises in the image, while an arm held out diagonally shows its whole length.
    turned_max_upper_arm: float | None = setting(None, NOT_NEGATIVE)
    # An Ambiguous view counts as Side when the shoulders lie within this many nose-to-neck
    # lengths of each other across the image (None = the view rule alone): seen from above or
    # below, a profile's near and far shoulder separate up and down the image, not across it.
    side_max_shoulder_dx: float | None = setting(None, NOT_NEGATIVE)
    # Where the view reads Side (or Ambiguous as Side) and no side gesture reads, both arms count
    # as raised with both wrists at least this many nose-to-neck lengths above their shoulders
    # (None = off): in profile the shoulder line gives the arms no angle, and a side gesture's
    # other arm hangs.
    side_view_hands_over: float | None = setting(None, NOT_NEGATIVE)
    # A side gesture's other arm rests: its wrist within this of the torso's line from its
    # shoulder in the image, where seen (None = any).
    side_other_arm_deg: float | None = setting(None, between(0, 180))
    # A side gesture's arm with its elbow unseen counts straight where its wrist lies at least
    # this many nose-to-neck lengths from the shoulder, the line between them square to the torso
    # (None = off: no side gesture).
    side_unseen_elbow_reach: float | None = setting(None, NOT_NEGATIVE)
    # An Ambiguous view whose arm states fit no frontal gesture reads a side gesture with the
    # shoulders up to this many nose-to-neck lengths across (None = off), where its upper arm
    # also points side_turned_ahead_deg from the shoulder line in 3D (without depth: never).
    side_turned_max_shoulder_dx: float | None = setting(None, NOT_NEGATIVE)
    side_turned_ahead_deg: tuple[float, ...] = setting((35.0, 135.0), ANGLES)
    # With a depth per joint (BlazePose's), an arm the 2D rules read none, hanging or out is read
    # again in 3D against the body's axes (gestures/arm_depth.py; off: the 2D rules alone, as
    # without depth): an upper arm within depth_level_deg of level is level, above it raised,
    # below hanging; a level one turned more than depth_max_turn_deg from the shoulder line
    # toward (or away from) the camera points at it and is no state;
    depth_arms: bool = False
    # An arm the 2D rules read raised is read again so too where β exceeds this (None = never):
    # an upper arm held out level toward a camera below rises in the image, out of Straight.
    depth_raised_min_beta_deg: float | None = setting(None, between(0, 180))
    # An arm the 2D rules read out is read again so too where its forearm runs within this of the
    # image's vertical (None = never): a forearm bent up or down toward a camera above or below
    # lines up with the upper arm in the image, while an arm held out level runs across it.
    depth_out_upright_deg: float | None = setting(None, between(0, 90))
    # ... or its elbow bent under this in the image (None = never), and one read forearm down
    # or up with its elbow straighter than this (a straight arm held out toward a camera above
    # or below runs down or up the image, read in 2D as a forearm upright on a short upper arm).
    depth_straight_elbow_deg: float | None = setting(None, between(0, 180))
    depth_level_deg: float = setting(45.0, between(0, 90))
    # An upper arm up to this far below the hanging bound counts as level where its forearm
    # points up (None = never): depth stretched along the camera's axis tilts the body's up.
    depth_up_tilt_deg: float | None = setting(None, between(0, 90))
    depth_max_turn_deg: float = setting(80.0, between(0, 180))
    # ... but an arm bent up or down, or a straight one the image shows longer than
    # min_upper_arm_ratio (not end-on: the stretched depth overstates its turn), counts turned up
    # to this (None = depth_max_turn_deg): its forearm shows the state wherever it points.
    depth_bent_max_turn_deg: float | None = setting(None, between(0, 180))
    # a level upper arm's forearm is up, on along the upper arm (out) or down, whichever it is
    # nearest, if within depth_forearm_deg of it;
    depth_forearm_deg: float = setting(60.0, between(0, 180))
    # a side gesture's arm straight and square to the torso in 3D (within depth_side_torso_deg:
    # the image's perspective no longer widens it) points ahead, more than depth_ahead_deg from
    # the shoulder line (a T-pose's arm is square to the torso too); and the pose step's depth
    # error on a limb (two joints' depths) is depth_sigma torso lengths.
    depth_side_torso_deg: tuple[float, ...] = setting((60.0, 120.0), ANGLES)
    depth_ahead_deg: float = setting(20.0, between(0, 90))
    # ... its window widened by this on the side of level the image denies (None: not; see
    # arm_depth.square_window: stretched depth reads an arm turned toward the camera off level).
    depth_side_turned_deg: float | None = setting(None, between(0, 90))
    # With depth, a side arm as short as this many nose-to-neck lengths counts where it is held
    # ahead in 3D: turned toward the camera, not pointing at it (None: min_side_arm_ratio).
    depth_min_side_arm_ratio: float | None = setting(None, NOT_NEGATIVE)
    depth_sigma: float = setting(0.2, POSITIVE)
    # An arm whose elbow is unseen takes its state from the hand's direction from the shoulder,
    # in degrees from the image's up: raised under the first bound, forearm up under the second,
    # out under the third, forearm down under the fourth (None = off: no state); and from its
    # reach in shoulder widths: raised at least the first, forearm up under the second (a bent
    # arm's), out at least that (a straight arm's). Only with the torso seen and at most
    # unseen_elbow_max_torso shoulder widths long (the shoulders facing the camera).
    unseen_elbow_sectors_deg: tuple[float, ...] | None = setting(None, ASCENDING_ANGLES)
    unseen_elbow_reach: tuple[float, ...] | None = setting(None, INCREASING)
    unseen_elbow_max_torso: float = setting(2.0, NOT_NEGATIVE)


@dataclass(frozen=True)
class LooseGestureProfile(GestureProfile):
    """The default profile, for people who hold their arms loosely and for 2D perspective.

    Real arms sit 20-45° off level (BlazePose on the development photos: upper arms meant level
    at β 135-173°), elbows meant square at 46-80°, so Straight opens to ±50° and Perpendicular
    to 45°, the two meeting at 130° without a gap (the paper: ±40° and ±30°, a gap 120-140°);
    a side gesture's arm may sag or lift 40° off square to the torso (the paper: 30°).
    Wider classes alone read hands-on-hips (β 126-138°, elbow ~100°) as Down and a lying or
    bending body as anything; principled gates keep that out:
    - the wrist of a forearm down stands outside its shoulder: hands on hips leave it at most
      0.29 shoulder widths out (photos and the synthetic set alike), a forearm held down at
      least 0.39 (synthetic, 99.5%), so 0.35. A forearm up needs only 0.1: a hand at the ear
      stays inside the shoulder (synthetic: at most -0.09), while real people hold Up with the
      forearm leaning in, the wrist 0.29-0.35 out (BlazePose skeletons of the Up photos, varied
      as pose2drone/eval/gestures/variations.py does: the 0.35 gate lost 8% of them that the
      paper's rules kept);
    - the torso within 30° of upright, and at least 0.7 shoulder widths long (standing: ~1.35
      synthetic, 1.4-1.8 on the photos; lying towards the camera foreshortens it below; a drone
      up to 40° above or below the shoulders shortens it to ~1.0, 1st percentile 0.86, least
      0.77 of 18,000 foreshortened gestures, seeds 0-4: one shoulder width lost Cheese 10% of
      those views, 0.8 lost 5-16 gestures of 3,600 a seed; under 0.8 squatting, bending, lying
      and push-ups read no gesture all the same, the tilt and the arms keep them out);
    - limbs seen end-on (pointing at the camera) do not count: an upper arm under 0.4 shoulder
      widths (face on ~0.85), a side arm under 2 nose-to-neck lengths (in profile ~3); but an
      upper arm end-on with a forearm upright (within 30° of the image's vertical) and at least
      0.75 shoulder widths long (face on ~0.7, longer nearer the camera) is a bent arm held
      toward the camera: forearm up or down;
    - where the elbow angle falls in neither class, an upright forearm (within 30° of vertical)
      still reads forearm up or down: an upper arm turned toward a camera above or below swings
      down or up in the image, closing the elbow angle under 45° (synthetic foreshortened, seed
      0: mean 0.867 -> 0.888, Up 0.82 -> 0.87, Left 0.86 -> 0.91; standard and no-gesture
      figures unchanged). Where the elbow angle reads Straight, a forearm hanging upright is
      forearm down, not out: an upper arm slanting down toward a camera below, not a straight
      arm, whose forearm stays within 50° of level (0.888 -> 0.901, Down 0.76 -> 0.84, Forward
      0.84 -> 0.87). Not so for a forearm pointing up there (arm signals, seed 1: 13 -> 16
      events, Up and Ccw), nor for a forearm of 0.6 on an upper arm end-on (13 -> 14; with no
      minimum a T-pose arm at the camera read as forearm up). An upper arm held level toward a
      camera above runs down the image and reads hanging: a forearm rising upright from it is
      forearm up (0.901 -> 0.916, Up 0.87 -> 0.94; a hand at the ear stays inside the shoulder);
    - a forearm plumb (within 20° of the image's vertical): one held down from an elbow bent
      square needs its wrist only 0.1 shoulder widths out, as a forearm up does, since a hand on
      the hip slants the forearm in to the waist (synthetic: 28° and more off plumb), while Down
      with the upper arm turned toward the camera keeps it plumb and the elbow's reach short; and
      where the elbow angle reads Straight, one held up on an upper arm under 0.8 shoulder widths
      is forearm up: an upper arm held level toward a camera below rises in the image, an arm
      held out and up shows its whole length (synthetic foreshortened, seed 0, both: 0.973 ->
      0.979, Left 10 -> 5 misses of 300, Up 9 -> 5; without depth 0.916 -> 0.926, Down 47 -> 39;
      with a slanted elbow too, reaching and a T-pose read Forward);
    - where the view reads Side (or Ambiguous as Side) and no side gesture does, both arms count
      as raised with both wrists 2 nose-to-neck lengths above their shoulders: in profile the
      shoulder line is end-on and gives the arms no angle (one raised arm reads out, a T-pose's
      arms end-on raised), the hands' height does; a side gesture's other arm hangs, and Up's
      hands rise about 1.5 (Cheese turned 80-90° from the camera: none -> Cheese);
    - a gesture is held: over 0.65 s no elbow or wrist moved faster than 0.15 body sizes a
      second, measured from the shoulders (a drone yawing or climbing moves the whole person in
      the image) and averaged over 0.2 s, so the box the path stays in spans at most ~0.1.
      Comparing only the ends of 0.3 s let arm signals through at their turnarounds (19 / 13 / 6
      events in 10 min, seeds 0-2; none now; 0.5 s in image coordinates let one through). Pose
      noise of 0.5% of the height fails 1% of held frames, 1% noise a quarter of them. In the demo a
      gesture fires about 1 s after the arms are in place. Each elbow and wrist was seen 0.65 s
      ago (a body rising from a bend shows its arms already in a shape), and the user was
      watched that long;
    - one dropped point of the shoulder line (neck, shoulders) is put back from the other two:
      with a 0.2% drop rate per joint the seven a gesture needs lose ~1.4% of frames otherwise;
    - an Ambiguous view is read as Side where the shoulders lie within 0.4 nose-to-neck lengths
      across the image: from a drone above or below the shoulders, a profile's shoulders separate
      up and down the image (0.5-1.4 nose-to-neck lengths apart, 0.02-0.25 across), so the view
      rule finds them too far apart for Side, and one ear only: Ambiguous (synthetic
      foreshortened, seed 0: Side-Right 0.35 -> 0.87, Side-Left 0.32 -> 0.87; standard 0.95 ->
      0.98 and 0.97 -> 1.0; no-gesture false triggers 0.27% -> 0.40%, arm signals' events
      unchanged);
    - with BlazePose's depth per joint, an arm these rules read none or hanging is read again in
      3D against the body's own axes (gestures/arm_depth.py), each limb's depth fused with its
      length from the torso's; a side arm may be square to the torso in 3D where the image's angle
      fails. Depth adds states, never takes one away, and rereads no other state: on the
      development photos its z reads arms held out as bent or hanging (synthetic foreshortened,
      seed 0, depth stretched 1-3 times with ~7 cm noise: mean 0.916 -> 0.968; OpenPose skeletons,
      without depth, read as before). Depth rereads raised too where β exceeds 110°: an upper arm
      held out level toward a camera below rises in the image, out of Straight (0.976 -> 0.979,
      Forward 12 -> 9, Right 10 -> 8). A level upper arm counts up to 85° from the shoulder line
      (80°: Down 10 -> 8), a side arm held ahead from 15° off it (20°: Side-Right 17 -> 11; a
      T-pose's arm in the image plane reads 14.5° there), and one as short as 1.5 nose-to-neck
      lengths in the image where it is held ahead in 3D: turned toward the camera, not pointing
      at it (Side-Left 11 -> 7; the image alone keeps 2, under which a T-pose's near arm in
      profile read Side);
    - a side gesture's other arm rests: its wrist, where seen, within 35° of the torso's line
      from its shoulder in the image (a hanging arm runs along the torso, from any camera:
      synthetic side gestures at most 27°; a T-pose's other arm 79° and more, squatting and
      sitting arms held forward 27-110°). That alone drops the false triggers, seeds 0-4, from
      0.47/0.40/0.33/0.27/0.20% to 0.20/0.27/0.07/0.07/0.07%, and lets the 3D rules take a side
      arm from 45° below level to 30° above (today 30° either way; real arms sag, the synthetic
      ones up to 35° below) and held ahead from 10° off the shoulder line (15°), widened on the
      side of level the image denies by 15° more: an arm turned toward a camera above runs down
      the image while the stretched depth tilts the body's up toward the camera with it, reading
      it raised (and from below lowered); a raised arm rises in the image from any camera, so a
      raised one reaching up or one arm raised stays out. An Ambiguous view reads as Side with
      the shoulders up to 0.45 nose-to-neck lengths across (0.4: side gestures turned off
      profile by the drone's offset reach 0.52). Synthetic foreshortened, seeds 0-4, worst
      misses of 300: Side-Left 16 -> 5, Side-Right 11 -> 7; false triggers 0.20/0.27/0.07/
      0.07/0.13%; frontal gestures' figures unchanged;
    - an arm whose elbow is unseen (hidden behind the torso, or dropped) reads from where its hand
      lies from the shoulder: within 20° of the image's up and at least 1 shoulder width over it
      raised, up to 70° forearm up (nearer than 1.3: a square elbow reaches ~1.1, a straight arm
      ~1.6), up to 115° out (1.3 and farther), up to 160° forearm down, the hand outside the
      shoulder as above; only with the torso at most 2 shoulder widths long (face on ~1.35):
      toward a profile the shoulder line shrinks and a T-pose's hand lies far out (without it, no-
      gesture false triggers 0.47% -> 0.60%, seed 0). Foreshortened, seeds 0-4: misses with the
      elbow unseen 59 -> 12, mean 0.980/0.979/0.976/0.979/0.978 -> 0.984/0.982/0.979/0.981/0.980;
      standard 0.991/0.992/0.991/0.989/0.993 -> 0.993/0.994/0.993/0.994/0.995, false triggers
      unchanged. An unseen wrist stays none: an upper arm held out holds out, forearm up and down
      alike, and the table's one fit for the other arm (its out: Left) is a T-pose too;
    - depth rereads out too where the forearm runs within 30° of the image's
      vertical or the elbow bends under 150° there (a forearm bent up or down toward a camera
      above or below lines up with its upper arm; an arm held out runs across the image, its
      elbow at 165-180° on the photos), and forearm down where the elbow is straighter than 150°
      (read so from a forearm hanging upright, as a straight arm held toward a camera below
      shows). An upper arm read up to 20° past hanging with its forearm up is level: depth
      stretched along the camera's axis tilts the body's up, and a hanging upper arm lifts its
      forearm only folded to the shoulder (a push-up's arm reads 165°). A bent arm counts turned
      up to 90° (straight ahead): its forearm shows the state wherever the upper arm points; a
      straight one pointing at the camera stays none past 85°. Synthetic foreshortened, seeds
      0-4, misses of 3,000 frontal gestures a seed, summed: 284 -> 239 (out upright) -> 224
      (past hanging) -> 201 (bent out, straight down) -> 190 (bent arm turned 90°); worst seed:
      Forward 11 -> 9, Up 10 -> 6, Backward 10 -> 5, Right 10 -> 9, Left 9 -> 8, Down 8 -> 7;
      standard figures unchanged, false triggers 0.40% -> 0.33% at seed 1, the rest unchanged;
    - depth rereads forearm up too where the image's elbow is straighter than 150° (the 2D rules
      read it so from a plumb forearm on a short upper arm, as a straight arm held out toward a
      camera below shows); any level arm holds its state turned up to 100° from the shoulder
      line (was 90°), but a straight one the image shows end-on, pointing at the camera, still
      none past 85°: depth stretched k times along the camera's axis reads a
      turn t toward it as atan(k tan t), a 75° turn (60° toward the camera and 15° of joint
      play) 85° at k = 3, and its noise scatters that further (at 110° crossed arms, a push-up
      and a bend false-trigger); and an arm with its elbow unseen reads from its hand with the
      torso up to 2.3 shoulder widths long (the shoulders ~55° off the camera; unchanged false
      triggers up to 3). Synthetic foreshortened, seeds 0-4, worst misses of 300: Forward 9 -> 8
      (forearm up reread) -> 7 (turn) -> 6 (torso), Left 7 -> 6, Cw 4 -> 3, Video 4 -> 3; the
      rest and the standard figures, false triggers included, unchanged. What is left there is
      mostly an unseen wrist, which stays none: the synthetic one is nearly always a random drop
      (not hidden behind the torso), so nothing in the frame tells out, forearm up and down
      apart, and the table's completions from the other arm are two or three gestures, or a
      T-pose's;
    - side gestures turned toward the camera or half hidden: with depth a side arm as short as
      1.25 nose-to-neck lengths counts (1.5; it must still be held ahead in 3D, and the other arm
      rest); an unseen nose stands at the eyes' midpoint (the face's direction and scale then
      still read); an arm with its elbow unseen counts straight reaching 3 nose-to-neck lengths,
      its shoulder-to-wrist line square to the torso (in profile a straight arm reaches ~3-4.5, a
      square elbow ~0.7 of that; 2.5 reads the same); and an Ambiguous view whose arms fit no
      frontal gesture reads a side one with the shoulders up to 0.5 across, its upper arm 35-135°
      from the shoulder line in 3D (the line shows there, so its bearing reads: a T-pose's arm
      turned toward the camera reads 28-31°, one reaching across the body 141°; 0.55 adds a
      forward reach, 1 false trigger at seed 1). Synthetic foreshortened, seeds 0-4, misses of
      300: Side-Right 7/4/4/1/3 -> 3/2/2/0/3, Side-Left 4/2/3/5/5 -> 1/0/2/0/1; standard side
      misses 4/2/3/1/3 -> 1/0/2/1/1; frontal figures and false triggers unchanged.
    """

    straight_deg: tuple[float, ...] = setting((130.0, 230.0), ANGLES)
    perpendicular_deg: tuple[float, ...] = setting((45.0, 130.0), ANGLES)
    side_torso_deg: tuple[float, ...] = setting((50.0, 130.0), ANGLES)
    upright_max_tilt_deg: float = setting(30.0, between(0, 180))
    min_upper_arm_ratio: float = setting(0.4, NOT_NEGATIVE)
    min_torso_ratio: float = setting(0.7, NOT_NEGATIVE)
    min_side_arm_ratio: float = setting(2.0, NOT_NEGATIVE)
    min_hand_out: float | None = setting(0.35, NOT_NEGATIVE)
    min_hand_up_out: float | None = setting(0.1, NOT_NEGATIVE)
    plumb_forearm_deg: float | None = setting(20.0, between(0, 90))
    max_hold_speed: float | None = setting(0.15, POSITIVE)
    complete_shoulders: bool = True
    nose_from_eyes: bool = True
    side_max_shoulder_dx: float | None = setting(0.45, NOT_NEGATIVE)
    side_view_hands_over: float | None = setting(2.0, NOT_NEGATIVE)
    side_other_arm_deg: float | None = setting(35.0, between(0, 180))
    side_unseen_elbow_reach: float | None = setting(3.0, NOT_NEGATIVE)
    side_turned_max_shoulder_dx: float | None = setting(0.5, NOT_NEGATIVE)
    upright_forearm_deg: float | None = setting(30.0, between(0, 90))
    end_on_min_forearm: float | None = setting(0.75, NOT_NEGATIVE)
    turned_max_upper_arm: float | None = setting(0.8, NOT_NEGATIVE)
    depth_arms: bool = True
    depth_raised_min_beta_deg: float | None = setting(110.0, between(0, 180))
    depth_out_upright_deg: float | None = setting(30.0, between(0, 90))
    depth_straight_elbow_deg: float | None = setting(150.0, between(0, 180))
    depth_up_tilt_deg: float | None = setting(20.0, between(0, 90))
    depth_max_turn_deg: float = setting(85.0, between(0, 180))
    depth_bent_max_turn_deg: float | None = setting(100.0, between(0, 180))
    depth_side_torso_deg: tuple[float, ...] = setting((45.0, 120.0), ANGLES)
    depth_ahead_deg: float = setting(10.0, between(0, 90))
    depth_side_turned_deg: float | None = setting(15.0, between(0, 90))
    depth_min_side_arm_ratio: float | None = setting(1.25, NOT_NEGATIVE)
    unseen_elbow_sectors_deg: tuple[float, ...] | None = setting((20.0, 70.0, 115.0, 160.0), ASCENDING_ANGLES)
    unseen_elbow_reach: tuple[float, ...] | None = setting((1.0, 1.3), INCREASING)
    unseen_elbow_max_torso: float = setting(2.3, NOT_NEGATIVE)


@dataclass(frozen=True)
class GestureConfig(Section):
    # "default", "paper" (the paper's own rules) or "learned" (a classifier trained on the
    # synthetic multi-view person, shipped in pose2drone/gestures/learned_profile.npz; its arm
    # states, shown on the HUD, and its hold check are the default profile's).
    profile: str = setting("default", one_of("default", "paper", "learned"))
    default: LooseGestureProfile = field(default_factory=LooseGestureProfile)
    paper: GestureProfile = field(default_factory=GestureProfile)
    # A joint below this confidence counts as unseen (OpenPose reports weak joints as low scores).
    joint_min_confidence: float = setting(0.1, FRACTION)
    # The paper's temporal stability: N consecutive frames; the same gesture again after t.
    stable_frames: int = setting(3, at_least(1), paper="temporal stability, N")
    repeat_after_s: float = setting(0.625, NOT_NEGATIVE, paper="temporal stability, t")
    # TOML files whose gestures are added to the built-in table (pose2drone/gestures/table.toml).
    extra_tables: tuple[str, ...] = setting((), EXISTING_FILES)

    @property
    def active_profile(self) -> GestureProfile:
        return self.paper if self.profile == "paper" else self.default  # learned: the default's rules beside it


@dataclass(frozen=True)
class IdentityConfig(Section):
    """Who the user is (perception/identity): head box, dlib face match, track following."""

    # The head box is the hull of the head joints widened by this fraction of its longer side.
    head_box_margin: float = setting(0.1, NOT_NEGATIVE)
    # dlib's own threshold on the face-descriptor distance.
    match_threshold: float = setting(0.6, POSITIVE)
    # Which registered user to follow; "" = whoever registered is matched first.
    user: str = ""
    # A matched track's face is checked again after this many frames (the embedding is costly:
    # 0.15-0.6 s on a CPU without BLAS); a face that did not match is retried after retry_frames.
    recheck_frames: int = setting(300, at_least(1))
    retry_frames: int = setting(30, at_least(1))
    max_embeddings_per_frame: int = setting(1, at_least(1))
    # A face narrower than this gives no trustworthy embedding.
    min_face_px: int = setting(24, POSITIVE)
    # A head box that moves more than this many widths in one frame is someone else (an id swap).
    jump_widths: float = setting(1.0, POSITIVE)
    # After losing the user's track, the nearest head box within this many widths of the last
    # one is taken for the user (the paper's rule), for up to forget_frames frames.
    reacquire_widths: float = setting(2.0, POSITIVE)
    forget_frames: int = setting(90, at_least(1))
    # Nor may its height differ by more than this factor (someone nearer or farther, passing by).
    same_size_ratio: float = setting(1.3, at_least(1))
    # "Tracked, not seen": confidence halves every this many frames since the last face match.
    tracked_half_life_frames: int = setting(150, at_least(1))


@dataclass(frozen=True)
class DistanceConfig(Section):
    """How far the user is (perception/distance)."""

    # "regression" (the default network), "paper" (the paper's classifier with its continuous
    # post-processing) or "geometric" (the pinhole baseline with average human sizes).
    method: str = setting("regression", one_of("regression", "paper", "geometric"))
    # A model file from `pose2drone distance train`; "" = the one shipped for the method.
    model: str = setting("", EXISTING_FILE_OR_EMPTY)
    # The paper's five classes: its classifier learns these distances and interpolates between them.
    classes_cm: tuple[float, ...] = setting((100.0, 150.0, 200.0, 250.0, 300.0), INCREASING, paper="distance classes")
    # The networks `distance train` builds: the paper's is 4 hidden layers of 1000 units; the
    # regression needs far less to learn a body's shape.
    paper_layers: int = setting(4, at_least(1), paper="distance network, 4 x 1000")
    paper_width: int = setting(1000, at_least(1), paper="distance network, 4 x 1000")
    regression_layers: int = setting(4, at_least(1))
    regression_width: int = setting(256, at_least(1))
    dropout: float = setting(0.2, BELOW_ONE)


@dataclass(frozen=True)
class PidGains(Section):
    """One PID: output = kp·e + ki·∫e + kd·de/dt, clamped to ±output_limit; the integral term
    alone never exceeds ±integral_limit (anti-windup, with conditional integration)."""

    kp: float = setting(0.0, NOT_NEGATIVE)
    ki: float = setting(0.0, NOT_NEGATIVE)
    kd: float = setting(0.0, NOT_NEGATIVE)
    output_limit: float = setting(1.0, POSITIVE)
    integral_limit: float = setting(1.0, NOT_NEGATIVE)


# Each loop's gains are their own type, so a TOML file that sets only kp keeps the other defaults.
@dataclass(frozen=True)
class YawGains(PidGains):
    kp: float = setting(160.0, NOT_NEGATIVE)
    ki: float = setting(40.0, NOT_NEGATIVE)
    output_limit: float = setting(60.0, POSITIVE)
    integral_limit: float = setting(30.0, NOT_NEGATIVE)


@dataclass(frozen=True)
class VerticalGains(PidGains):
    kp: float = setting(1.5, NOT_NEGATIVE)
    ki: float = setting(0.2, NOT_NEGATIVE)
    output_limit: float = setting(0.5, POSITIVE)
    integral_limit: float = setting(0.2, NOT_NEGATIVE)


@dataclass(frozen=True)
class ForwardGains(PidGains):
    kp: float = setting(1.0, NOT_NEGATIVE)
    ki: float = setting(1.5, NOT_NEGATIVE)
    kd: float = setting(0.3, NOT_NEGATIVE)
    output_limit: float = setting(0.8, POSITIVE)
    integral_limit: float = setting(0.8, NOT_NEGATIVE)


@dataclass(frozen=True)
class FeedForwardConfig(Section):
    """The user's own walking speed along the line of sight, added to the forward PID's output
    (control/user_speed.py)."""

    # Below 1: the PID keeps part of the work, so an error in the estimate is not flown in full.
    gain: float = setting(0.9, FRACTION)
    # Constant-acceleration filter on the user's position along the line of sight: the walker's
    # jerk as white noise (m²/s⁵), one distance reading's variance (m²), outlier gate.
    process_noise: float = setting(300.0, POSITIVE)
    measurement_noise: float = setting(0.05, POSITIVE)
    gate_sigmas: float = setting(5.0, POSITIVE)
    restart_after_outliers: int = setting(3, at_least(1))
    # No feed-forward for this long after the filter (re)starts, nor under this speed (noise of a
    # standing user), nor beyond this limit; the predicting acceleration is held to what a walker
    # does.
    warmup_s: float = setting(0.5, NOT_NEGATIVE)
    dead_band_mps: float = setting(0.1, NOT_NEGATIVE)
    limit_mps: float = setting(0.6, NOT_NEGATIVE)
    accel_limit_mps2: float = setting(1.0, POSITIVE)
    # The speed is predicted this far beyond now: what the setpoint smoother and the vehicle's
    # velocity lag take to fly it.
    lead_s: float = setting(0.3, NOT_NEGATIVE)
    # Readings further apart than this restart the estimate.
    max_gap_s: float = setting(0.5, POSITIVE)
    # Our own forward velocity follows the setpoint sent with this time constant (the vehicle's
    # speed loop; the simulator's); odometry is kept this long, beyond a perception latency.
    own_velocity_tau_s: float = setting(0.25, POSITIVE)
    memory_s: float = setting(2.0, POSITIVE)


@dataclass(frozen=True)
class FollowConfig(Section):
    """Face following (control/follow.py); gains tuned in the simulator (docs/control.md)."""

    target_distance_cm: float = setting(200.0, POSITIVE)
    # Head-box offsets are fractions of the frame (−0.5..0.5); inside the dead band they count as 0.
    dead_band: float = setting(0.02, between(0, 0.5))
    distance_dead_band_cm: float = setting(5.0, NOT_NEGATIVE)
    # yaw rate (deg/s) from the horizontal offset, positive = head right of centre = turn clockwise.
    yaw: YawGains = field(default_factory=YawGains)
    # climb (m/s) from the vertical offset, positive = head above centre.
    vertical: VerticalGains = field(default_factory=VerticalGains)
    # forward speed (m/s) from the distance error in metres, positive = too far; the derivative
    # is the distance filter's own rate estimate.
    forward: ForwardGains = field(default_factory=ForwardGains)
    # The user's walking speed added to the forward output, so a walker is followed without lag.
    feed_forward: FeedForwardConfig = field(default_factory=FeedForwardConfig)
    # Unseen user: turn towards where they were last seen (dead-reckoned through our own yaw) at
    # this rate, for up to search_s, once they are at least search_min_deg off the optical axis.
    search_rate_dps: float = setting(60.0, NOT_NEGATIVE)
    search_s: float = setting(3.0, NOT_NEGATIVE)
    search_min_deg: float = setting(20.0, between(0, 180))
    # The filtered head estimate stands in for this long after the last frame that showed the user.
    hold_estimate_s: float = setting(0.3, NOT_NEGATIVE)


@dataclass(frozen=True)
class ManeuverConfig(Section):
    """Gesture maneuvers (control/maneuvers.py): the paper's amounts, flown as smooth profiles."""

    move_cm: float = setting(40.0, POSITIVE, paper="maneuvers, Move")
    rotate_deg: float = setting(90.0, POSITIVE, paper="maneuvers, Rotate")
    speed_mps: float = setting(0.4, POSITIVE)
    yaw_rate_dps: float = setting(60.0, POSITIVE)
    # Raised-cosine ramps at both ends of every profile.
    ramp_s: float = setting(0.4, NOT_NEGATIVE)
    circle_speed_mps: float = setting(0.6, POSITIVE)
    circle_turn_deg: float = setting(90.0, POSITIVE)
    # Gestures arriving this soon after a maneuver ended are ignored: the user lowers their arms.
    cooldown_s: float = setting(1.0, NOT_NEGATIVE)
    # A gesture held on is one command: the recognizer repeats it every repeat_after_s while it
    # is held, and an event this close to the previous one of the same name is that same hold.
    held_gap_s: float = setting(1.0, NOT_NEGATIVE)


@dataclass(frozen=True)
class ManualConfig(Section):
    """Keyboard flying (control/modes.py): a key press commands this speed for hold_s (key repeat renews it)."""

    speed_mps: float = setting(0.5, POSITIVE)
    yaw_rate_dps: float = setting(45.0, POSITIVE)
    hold_s: float = setting(0.3, POSITIVE)


@dataclass(frozen=True)
class SmootherConfig(Section):
    """Kalman filters (control/smoother.py), constant-velocity models per axis."""

    # Setpoint stream: process noise (units/s² spectral density) and measurement noise (units²).
    setpoint_process_noise: float = setting(1.0, POSITIVE)
    setpoint_measurement_noise: float = setting(0.01, POSITIVE)
    # Follow measurements: head centre as a fraction of the frame, distance in cm.
    head_process_noise: float = setting(0.5, POSITIVE)
    head_measurement_noise: float = setting(1e-4, POSITIVE)
    distance_process_noise: float = setting(1000.0, POSITIVE)
    distance_measurement_noise: float = setting(100.0, POSITIVE)
    # A measurement further than this many standard deviations from the prediction is skipped as an
    # outlier; restart_after_outliers of them in a row restart the filter there.
    gate_sigmas: float = setting(5.0, POSITIVE)
    restart_after_outliers: int = setting(3, at_least(1))


@dataclass(frozen=True)
class SafetyConfig(Section):
    """The safety supervisor (control/safety.py): last before the backend."""

    max_horizontal_mps: float = setting(1.0, POSITIVE)
    max_vertical_mps: float = setting(0.8, POSITIVE)
    max_yaw_rate_dps: float = setting(90.0, POSITIVE)
    perception_timeout_s: float = setting(0.3, POSITIVE)
    # A gesture counts if its frame was captured at most this long before the tick that reads it:
    # a frame perceived slowly (a loaded machine) still starts its maneuver, a lagging camera's not.
    gesture_max_age_s: float = setting(1.0, POSITIVE)
    user_lost_hover_s: float = setting(3.0, POSITIVE)
    user_lost_land_s: float = setting(20.0, POSITIVE)
    height_ceiling_m: float = setting(3.0, POSITIVE)
    battery_floor_pct: float = setting(15.0, between(0, 100))
    # A takeoff needs a camera frame captured at most this long ago: nobody flies blind.
    takeoff_frame_max_age_s: float = setting(1.0, POSITIVE)
    # A land the vehicle refuses is asked again this long after, with a warning each time it is
    # refused (docs/safety.md, "A land that fails").
    land_retry_s: float = setting(2.0, POSITIVE)
    # After this many refusals the escalation below: "retry" hovers and keeps asking (a motors-off
    # drops the vehicle on whoever stands under it; a plain hover gives the land up), "hover"
    # stops asking and hands the vehicle back to the operator, "emergency" stops the motors.
    land_attempts: int = setting(3, at_least(1))
    on_land_refused: str = setting("retry", one_of("retry", "hover", "emergency"))

    def check(self) -> None:
        if self.user_lost_hover_s > self.user_lost_land_s:
            raise InvalidValue("user_lost_hover_s", self.user_lost_hover_s,
                               f"must be <= user_lost_land_s ({self.user_lost_land_s:g}): hover first, then land")


@dataclass(frozen=True)
class SimConfig(Section):
    """The closed-loop simulator (sim/drone.py, sim/closed_loop.py): simulated time, fixed seed."""

    seed: int = setting(7, NOT_NEGATIVE)
    control_hz: float = setting(30.0, POSITIVE)
    perception_fps: float = setting(15.0, POSITIVE)
    # Capture to result, as a pose estimator on a laptop adds.
    perception_latency_s: float = setting(0.1, NOT_NEGATIVE)
    # Each body velocity axis and the yaw rate follow their setpoint with this time constant.
    velocity_tau_s: float = setting(0.25, POSITIVE)
    yaw_tau_s: float = setting(0.15, POSITIVE)
    max_horizontal_mps: float = setting(2.0, POSITIVE)
    max_vertical_mps: float = setting(1.0, POSITIVE)
    max_yaw_rate_dps: float = setting(120.0, POSITIVE)
    # Quadratic drag (1/m): what the vehicle's own speed loop leaves uncorrected.
    drag_per_m: float = setting(0.05, NOT_NEGATIVE)
    takeoff_height_m: float = setting(1.0, POSITIVE)
    climb_mps: float = setting(0.6, POSITIVE)
    # The distance estimate's relative noise (1 sigma) where ground truth stands in for the model.
    distance_noise: float = setting(0.05, NOT_NEGATIVE)


@dataclass(frozen=True)
class AppConfig(Section):
    """`pose2drone fly` (pose2drone/flight/, hud/, flightlog/): the threads, the HUD, photos and the flight log."""

    # Faster than the camera, so a fresh perception result waits at most 20 ms for its tick.
    control_hz: float = setting(50.0, POSITIVE)
    # OpenCV's worker threads, for the whole process (0: OpenCV's default, one per core). The
    # flight's own threads (perception, control, the log's encoder) already share the cores, and
    # OpenCV's pool spins while it waits for work: 1.3 ms of CPU per logged frame on two cores.
    opencv_threads: int = setting(1, NOT_NEGATIVE)
    # Loopback by default: the HUD is a control surface. Another address needs --hud-host and a token.
    hud_host: str = "127.0.0.1"
    hud_port: int = setting(8765, PORT_OR_ANY)
    hud_jpeg_quality: int = setting(75, between(1, 100))
    # The HUD encodes at most this many frames a second (caps its share of the CPU beside the pose model).
    hud_max_fps: float = setting(30.0, POSITIVE)
    # Flight logs and photos go here, one folder per run.
    out_dir: str = "flights"
    # A fault (Ctrl-C, a crashed worker, a lost source): hover this long, then land ("land") or
    # keep hovering until the operator acts ("hold").
    on_fault: str = setting("land", one_of("land", "hold"))
    fault_hold_s: float = setting(1.0, NOT_NEGATIVE)
    # A headless --takeoff waits at most this long for a camera frame fresh enough for the supervisor
    # (and a recording flown with --takeoff as long for the vehicle to be in the air).
    takeoff_wait_s: float = setting(10.0, POSITIVE)
    # The flight log is flushed to disk at least this often: a crash loses at most this much (0: every write).
    log_flush_s: float = setting(0.5, NOT_NEGATIVE)
    # The camera in the log: every Nth perceived frame (0: none), as H.264 on /camera/video
    # (foxglove.CompressedVideo; the Tello's own stream as received, every frame) or as JPEG on
    # /camera/image (foxglove.CompressedImage, at log_image_quality: about 6 times the size).
    log_image_every: int = setting(1, NOT_NEGATIVE)
    log_video: str = setting("h264", one_of("h264", "jpeg"))
    log_video_profile: str = setting("baseline", one_of("baseline", "main"))
    # A reader seeks to a keyframe: the first frame this long after the last is one (so at
    # perception's rate, 2 FPS or more, they are at most 2 s apart).
    log_keyframe_s: float = setting(1.5, POSITIVE)
    log_image_quality: int = setting(75, between(1, 100))
    # `fly --foxglove`: the Foxglove WebSocket server's address (loopback unless --foxglove-host says otherwise).
    foxglove_host: str = "127.0.0.1"
    foxglove_port: int = setting(8766, PORT_OR_ANY)
    # The camera's pitch (degrees, + looking down) for the distance fusion with the drone's height;
    # unset, the distance comes from the image alone.
    camera_pitch_deg: float | None = setting(None, between(-90, 90))


@dataclass(frozen=True)
class Config:
    pose: PoseConfig = field(default_factory=PoseConfig)
    view: ViewConfig = field(default_factory=ViewConfig)
    video: VideoConfig = field(default_factory=VideoConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    gestures: GestureConfig = field(default_factory=GestureConfig)
    tello: TelloConfig = field(default_factory=TelloConfig)
    mavlink: MavlinkConfig = field(default_factory=MavlinkConfig)
    identity: IdentityConfig = field(default_factory=IdentityConfig)
    follow: FollowConfig = field(default_factory=FollowConfig)
    maneuvers: ManeuverConfig = field(default_factory=ManeuverConfig)
    manual: ManualConfig = field(default_factory=ManualConfig)
    smoother: SmootherConfig = field(default_factory=SmootherConfig)
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    distance: DistanceConfig = field(default_factory=DistanceConfig)
    app: AppConfig = field(default_factory=AppConfig)


def overlay(base: Any, data: dict[str, Any], where: str = "") -> Any:
    """`base` with the keys of `data` replaced; nested tables start from base's own values, so
    naming one gain of a loop keeps that loop's other defaults. A bad value is an InvalidValue
    naming its table `where`."""
    if not isinstance(data, dict):
        raise ConfigError(f"{where or 'config'}: expected a table, got {type(data).__name__}")
    cls = type(base)
    hints = typing.get_type_hints(cls)
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ConfigError(f"{where or 'config'}: unknown {noun(len(unknown), 'key')} {', '.join(unknown)}")
    try:
        values = {name: _coerce(hints[name], value, name, f"{where}.{name}" if where else name, getattr(base, name))
                  for name, value in data.items()}
        return dataclasses.replace(base, **values)
    except InvalidValue as exc:
        raise (exc if exc.table else exc.within(where)) from None


_TYPE_WORDS = {int: "an integer", float: "a number", str: "a string", bool: "true or false"}


def _coerce(hint: Any, value: Any, name: str, table: str, current: Any = None) -> Any:
    """`value` as type `hint`; `name` is its key in its table, `table` the full path a nested table gets."""
    if dataclasses.is_dataclass(current):
        return overlay(current, value, table)
    if dataclasses.is_dataclass(hint):
        return overlay(hint(), value, table)
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        for option in typing.get_args(hint):
            if option is type(None) and value is None:
                return None
        hint = next(a for a in typing.get_args(hint) if a is not type(None))
        origin = typing.get_origin(hint)
    if origin is tuple:
        (item,) = {a for a in typing.get_args(hint) if a is not Ellipsis}
        if not isinstance(value, list):
            raise InvalidValue(name, value, "must be a list")
        return tuple(_coerce(item, v, name, table) for v in value)
    if hint is float and isinstance(value, int) and not isinstance(value, bool):
        if abs(value) > sys.float_info.max:  # TOML integers have no size limit; floats do
            raise InvalidValue(name, value, "must be a finite number")
        return float(value)
    if hint in _TYPE_WORDS and type(value) is not hint:
        raise InvalidValue(name, value, f"must be {_TYPE_WORDS[hint]}")
    return value


def load_config(path: str | Path | None = None) -> Config:
    """The defaults, overlaid with a TOML file when one is given."""
    if path is None:
        return Config()
    return overlay(Config(), read_config_file(path), "")


def read_config_file(path: str | Path) -> dict[str, Any]:
    """The file's tables as written, before they meet the defaults."""
    try:
        return tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"config file not found: {path}") from None
    except OSError as exc:  # a folder, no permission, ...
        raise ConfigError(f"{path}: cannot read ({exc.strerror})") from None
    # RecursionError: arrays or inline tables nested too deep for the parser.
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, RecursionError) as exc:
        raise ConfigError(f"{path}: not valid TOML ({exc})") from None


def config_as_dict(config: Any) -> dict[str, Any]:
    return dataclasses.asdict(config)
