"""What the running app records: one FrameRecord per perceived frame, one TickRecord per control
tick, one Event per thing that happened. The flight log stores their JSON forms, the HUD shows
them and `replay` reads them back; the JSON round trip is exact (floats keep every bit, NaN
becomes null and comes back NaN)."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

from pose2drone.runtime.loop import ControlOutput
from pose2drone.types import GestureEvent, Observation, Setpoint, Skeleton, Telemetry, User


def number(value: float | None) -> float | None:
    """A float for JSON: NaN and infinities become null."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _nulled(value: Any) -> Any:
    """`value` with NaN and infinities as null, as the records write them."""
    if isinstance(value, float):
        return number(value)
    if isinstance(value, dict):
        return {k: _nulled(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_nulled(v) for v in value]
    return value


def strict_json(value: Any) -> str:
    """Compact JSON with NaN as null (strict JSON has no NaN)."""
    try:
        return json.dumps(value, allow_nan=False, default=str, separators=(",", ":"))
    except ValueError:  # a NaN the record left in (an event's data)
        return json.dumps(_nulled(value), allow_nan=False, default=str, separators=(",", ":"))


def from_number(value: Any) -> float:
    return math.nan if value is None else float(value)


def setpoint_json(sp: Setpoint) -> dict[str, Any]:
    return {"forward": number(sp.forward), "right": number(sp.right), "up": number(sp.up),
            "yaw_rate_dps": number(sp.yaw_rate_dps), "t": number(sp.t)}


def setpoint_from_json(data: dict[str, Any]) -> Setpoint:
    return Setpoint(from_number(data["forward"]), from_number(data["right"]), from_number(data["up"]),
                    from_number(data["yaw_rate_dps"]), from_number(data["t"]))


def observation_json(obs: Observation | None) -> dict[str, Any] | None:
    if obs is None:
        return None
    gesture = None if obs.gesture is None else {"name": obs.gesture.name, "t": obs.gesture.t,
                                          "action": obs.gesture.action}
    return {"t": obs.t, "offset_x": number(obs.offset_x), "offset_y": number(obs.offset_y),
            "distance_cm": number(obs.distance_cm), "gesture": gesture, "reading": obs.reading}


def observation_from_json(data: dict[str, Any] | None) -> Observation | None:
    if data is None:
        return None
    g = data.get("gesture")
    gesture = None if g is None else GestureEvent(str(g["name"]), float(g["t"]),
                                                 action=None if g.get("action") is None else str(g["action"]))
    return Observation(float(data["t"]), data.get("offset_x"), data.get("offset_y"), data.get("distance_cm"), gesture,
                       data.get("reading"))


def telemetry_json(tm: Telemetry) -> dict[str, Any]:
    return {"battery_pct": number(tm.battery_pct), "height_m": number(tm.height_m), "armed": tm.armed,
            "in_air": tm.in_air, "link_alive": tm.link_alive, "vehicle": tm.vehicle, "t": number(tm.t),
            "taken_over": tm.taken_over}


def telemetry_from_json(data: dict[str, Any]) -> Telemetry:
    return Telemetry(from_number(data["battery_pct"]), from_number(data["height_m"]), bool(data["armed"]),
                     bool(data["in_air"]), bool(data["link_alive"]), str(data["vehicle"]), from_number(data["t"]),
                     data.get("taken_over"))


def skeleton_json(sk: Skeleton) -> dict[str, Any]:
    return {"track_id": sk.track_id,
            "xy": [[number(x), number(y)] for x, y in sk.xy.tolist()],
            "confidence": [round(float(c), 4) for c in sk.confidence.tolist()]}


def user_json(user: User | None) -> dict[str, Any] | None:
    if user is None:
        return None
    b = user.head_box
    return {"name": user.name, "state": user.state.value, "confidence": round(float(user.confidence), 4),
            "track_id": user.skeleton.track_id, "head_box": [number(b.x0), number(b.y0), number(b.x1), number(b.y1)]}


@dataclass(frozen=True)
class Distance:
    distance_cm: float
    spread_cm: float  # one standard deviation (NaN where the method cannot say)
    method: str


@dataclass(frozen=True)
class Forming:
    """The gesture being held and how many of its N frames it has (k of N)."""

    name: str
    count: int
    needed: int


@dataclass(frozen=True, eq=False)
class FrameRecord:
    """One perceived frame: everything the pipeline made of it."""

    index: int
    t: float  # capture time (monotonic clock)
    done_t: float  # when its perception finished
    width: int
    height: int
    skeletons: tuple[Skeleton, ...]
    user: User | None
    view: str  # View.value
    arms: tuple[str, str] | None  # the user's right and left arm states
    forming: Forming | None
    gesture: str | None  # the gesture recognised on this frame (stable over N frames)
    distance: Distance | None
    observation: Observation  # what the controller reads

    def to_json(self, skeletons: bool = True) -> dict[str, Any]:
        """skeletons=False: without them (the HUD draws them into the video instead)."""
        d = self.distance
        return {
            "index": self.index, "t": self.t, "done_t": self.done_t, "width": self.width, "height": self.height,
            **({"skeletons": [skeleton_json(s) for s in self.skeletons]} if skeletons else {}),
            "user": user_json(self.user), "view": self.view,
            "arms": list(self.arms) if self.arms else None,
            "forming": None if self.forming is None else vars(self.forming).copy(),
            "gesture": self.gesture,
            "distance": None if d is None else {"distance_cm": number(d.distance_cm), "spread_cm": number(d.spread_cm),
                                                "method": d.method},
            "observation": observation_json(self.observation),
        }


@dataclass(frozen=True)
class TickRecord:
    """One control tick: the controller's inputs (enough to run it again) and what it sent."""

    t: float
    observation: Observation | None  # the newest perception result the controller was given
    keys: tuple[str, ...]  # Key values pressed since the last tick
    telemetry: Telemetry
    output: ControlOutput
    # A tick of the stop sequence (hover, then land), not of the controller: replay leaves it out.
    stopping: bool = False

    def to_json(self) -> dict[str, Any]:
        o = self.output
        return {
            "t": self.t, "observation": observation_json(self.observation), "keys": list(self.keys),
            "telemetry": telemetry_json(self.telemetry),
            "requested": setpoint_json(o.requested), "sent": setpoint_json(o.setpoint),
            "mode": o.mode.value, "action": o.action.value, "reason": o.reason,
            "command": None if o.command is None else o.command.value,
            "started": o.started, "photo": o.photo, "record": o.record, "maneuver": o.maneuver, "refused": o.refused,
            "stopping": self.stopping,
        }


# Event kinds: what `log summary` reports.
EVENT_KINDS = ("gesture", "maneuver", "mode", "command", "refusal", "photo", "recording", "warning", "fault", "start",
               "stop")


@dataclass(frozen=True)
class Event:
    t: float
    kind: str  # one of EVENT_KINDS
    text: str
    data: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {"t": self.t, "kind": self.kind, "text": self.text, "data": self.data}
