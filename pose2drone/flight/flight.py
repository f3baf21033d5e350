"""`pose2drone fly`: the whole house, wired.

Threads: the source's own reader (live sources) or a paced recording; the perception worker on
the newest frame; the control loop at `app.control_hz` in the calling thread, reading the newest
perception result (it never waits on the camera); a command runner for the calls that block
(takeoff, land); the HUD's server. Every tick is one step of the shared Loop (pose2drone/runtime/loop.py):
controller → smoother → supervisor → backend, commands through the same supervisor; it goes into
the flight log with the frames, events and refusals.

A fault (Ctrl-C, a crashed worker, a crashed tick, a lost link, a camera gone) stops motion first:
the vehicle hovers for `app.fault_hold_s`, then lands (`app.on_fault = "land"`) or hovers on until
the operator lands it ("hold"); run() then returns a non-zero code with the reason. The end of a
recorded source ends the flight the same way, with code 0, once a maneuver it asked for is
flown; with --takeoff a recording shows an empty scene until the vehicle is in the air, and only
then plays. A vehicle that never answered the connect ends run() at once with
code 1 and one line naming its address (nothing flew, so nothing is stopped), and the HUD port is
bound in __init__, before any vehicle is touched. A lost link (the telemetry says so) lands only
once the link is back within LINK_WAIT_S; otherwise the vehicle's own failsafe has it.
A vehicle taken over (a pilot switched its mode: the bridge's `taken_over`) gets nothing more
from us, not even a land. docs/safety.md has the whole picture and the fault tests.

Headless with the simulator, as the tests and benchmarks run it (the simulated vehicle is handed
in: the app never imports the simulator):

    config = load_config()
    flight = Flight(config, FlightOptions(backend="sim", source="DIR", out_dir=Path("out"), takeoff=True,
                    mode=Mode.GESTURE, loops=0, duration_s=10), backend=WallClockSim(config))
    result = flight.run()        # blocks; flight.hud_url is set once the HUD serves
"""

from __future__ import annotations

import dataclasses
import logging
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from bridges.base import Backend, BackendError
from pose2drone.flight.backends import make_backend
from pose2drone.flight.errors import VehicleUnreachable, connect_error
from pose2drone.flightlog.writer import FlightLog
from pose2drone.hud.feed import HudFeed
from pose2drone.hud.serve import open_hud
from pose2drone.hud.server import HudServer
from pose2drone.hud.state import WarningBoard, hud_state
from pose2drone.flight.keys import KeyInbox
from pose2drone.flight.live_server import LiveServer
from pose2drone.runtime.loop import ControlOutput, Loop
from pose2drone.flight.paced_source import PacedSource
from pose2drone.flight.opencv_threads import share_the_cores
from pose2drone.runtime.perception_pipeline import PerceptionPipeline
from pose2drone.flight.photos import save_photo
from pose2drone.runtime.records import Event, FrameRecord, TickRecord
from pose2drone.flight.video_recorder import VideoRecorder, elapsed_s
from pose2drone.flight.warning_tap import WarningNote, WarningTap
from pose2drone.flight.workers import PerceptionWorker
from pose2drone.runtime.command_runner import CommandRunner
from pose2drone.config import CameraProfile, Config
from pose2drone.control.commander import Phase, Request, Ruling, Verdict
from pose2drone.control.modes import Command, Key, Mode
from pose2drone.control.safety import Action
from pose2drone.perception.identity.face import FaceEmbedder
from pose2drone.perception.identity.templates import load_templates
from pose2drone.types import HOVER, Frame, Telemetry
from pose2drone.video.factory import make_source, source_camera
from pose2drone.video.source import FrameSource

log = logging.getLogger(__name__)

# How long landing may take before the app gives up waiting and exits anyway.
LAND_WAIT_S = 30.0
# How long a stop waits for a lost link to come back before it leaves the vehicle to its own
# failsafe (PX4 offboard loss, ArduPilot GUID_TIMEOUT; a Tello lands 15 s after our last command).
LINK_WAIT_S = 5.0


@dataclass(frozen=True)
class FlightOptions:
    backend: str
    source: str
    out_dir: Path
    connect: str | None = None
    mode: Mode = Mode.MANUAL
    takeoff: bool = False  # take off at start (headless runs); otherwise the T key does
    fps: float = 30.0  # a recorded source is played at this camera rate
    loops: int = 1  # times a recorded source plays (0: for ever)
    repeat: int = 1  # frames each image of a recording is shown for
    drop_late: bool = False  # a recording drops the frames perception is too slow for, as a camera
    hud: bool = True
    hud_host: str | None = None  # None: config.app.hud_host
    hud_port: int | None = None
    duration_s: float | None = None  # end the flight after this long (tests, benchmarks)
    foxglove_port: int | None = None  # serve the log's channels live to Foxglove on this port (None: not)
    foxglove_host: str | None = None  # None: config.app.foxglove_host


@dataclass(frozen=True)
class FlightResult:
    code: int  # the process's exit code
    reason: str
    log_path: Path
    frames: int
    ticks: int
    duration_s: float
    # Camera to setpoint, per perception result acted on: (capture time, milliseconds).
    latencies: tuple[tuple[float, float], ...]


# The vehicle (x, y, z m, yaw deg CCW) and the user (x, y m, height m) in the world, or None.
Poses = tuple[tuple[float, float, float, float], tuple[float, float, float] | None]


class _Stop(Exception):
    """Ends the control loop: why, and the exit code; hands_off: someone else flies the vehicle
    now (a pilot took over), so the stop sends it nothing at all."""

    def __init__(self, reason: str, code: int, urgent: bool = False, hands_off: bool = False) -> None:
        super().__init__(reason)
        self.reason, self.code, self.urgent, self.hands_off = reason, code, urgent, hands_off


def open_source(options: FlightOptions, config: Config) -> FrameSource:
    """Live sources as they are; a recording paced as a camera at options.fps."""
    source = make_source(options.source, config)
    if source.live:
        return source
    source.close()
    # With --takeoff the recording is what the flying camera sees: on the ground an empty scene.
    return PacedSource(lambda: make_source(options.source, config), options.fps, options.loops, options.repeat,
                       drop_late=options.drop_late, still_until_played=options.takeoff)


def default_pipeline(config: Config, camera: CameraProfile) -> Callable[[Frame, Telemetry | None], FrameRecord]:
    templates = load_templates()
    embedder = FaceEmbedder() if templates.names else None
    return PerceptionPipeline(config, templates, embedder, camera=camera).process


class Flight:
    def __init__(self, config: Config, options: FlightOptions, *, backend: Backend | None = None,
                 source: FrameSource | None = None,
                 process: Callable[[Frame, Telemetry | None], FrameRecord] | None = None,
                 clock: Callable[[], float] = time.monotonic, sleep: Callable[[float], None] = time.sleep,
                 poses: Callable[[], Poses | None] | None = None) -> None:
        """clock and sleep: the control loop's (tests drive it on a fake clock). poses: where the
        vehicle and the user are in the world, where the backend knows it (the simulator, wired
        by the fly command), for Foxglove's 3D panel."""
        self.config = config
        self.options = options
        self.clock = clock
        self._sleep = sleep
        self.out_dir = options.out_dir
        self.backend = backend or make_backend(options.backend, config, options.connect)
        self.source = source or open_source(options, config)
        camera = source_camera(options.source, config)  # the [camera] profile behind the frames
        self.runner = CommandRunner(self.backend)
        self.loop = Loop(config, self.backend, self.runner, options.mode, camera=camera)
        self.keys = KeyInbox(self._emergency_now)
        self._poses = poses
        self.recorder = VideoRecorder(self.out_dir, options.fps)
        self._was_in_air = False
        self._finishing: list[threading.Thread] = []  # videos stopped, their files still being finished
        self.live: LiveServer | None = None
        self.warnings = WarningTap(self._on_warning, self.clock)
        self._telemetry: Telemetry | None = None
        self.worker = PerceptionWorker(self.source, process or default_pipeline(config, camera),
                                       lambda: self._telemetry, self._on_perceived)
        self.hud_url: str | None = None
        self._interrupts = 0
        self._last: ControlOutput | None = None
        self._last_obs_t: float | None = None
        self._last_gesture: dict | None = None
        self._photo: dict | None = None
        self._photo_wanted = False
        self._fault: str | None = None
        self._latencies: deque[tuple[float, float]] = deque(maxlen=20_000)
        self._frame_times: deque[float] = deque(maxlen=60)
        self._warnings = WarningBoard()
        self._ticks = 0
        # Headless takeoff: asked of the supervisor, like the T key, once the camera shows something.
        self._takeoff_pending = options.takeoff
        self._announce: Callable[[str], None] | None = None
        self.feed: HudFeed | None = None
        self.server: HudServer | None = None
        # The folder and its log come last: a flight that cannot even start leaves nothing behind.
        made_folder = not self.out_dir.exists()
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.log = FlightLog(self.out_dir / "flight.mcap", config, self._meta(), video_tap=self.recorder.offer_unit)
        # A source that receives H.264 (the Tello) gives the log its stream as is: no re-encoding.
        self._source_video = self.source.pass_video(self.log.video)
        # The V-key video muxes the log's H.264 where the log has every frame so; else it encodes images.
        self._record_units = self._source_video or self.log.encodes_every_frame
        try:
            if options.hud:
                self._bind_hud()  # here, before run() connects: a busy port must not strand a connected vehicle
            if options.foxglove_port is not None:
                self._bind_foxglove()
        except Exception:
            self._discard_log(made_folder)
            raise

    def _discard_log(self, made_folder: bool) -> None:
        self.log.close()
        self.log.path.unlink(missing_ok=True)
        if made_folder:
            self.out_dir.rmdir()

    def _meta(self) -> dict[str, str]:
        o = self.options
        return {"backend": o.backend, "vehicle": o.connect or o.backend, "source": o.source, "mode": o.mode.value,
                "user": self.config.identity.user or "anyone registered"}

    # --- the threads' callbacks ---------------------------------------------------------------

    def press(self, name: str) -> bool:
        """A key from the HUD (any thread)."""
        return self.keys.press(name)

    def interrupt(self) -> None:
        """Ctrl-C: the first stops the flight safely, a second skips the hover before landing."""
        self._interrupts += 1

    def _emergency_now(self) -> None:
        try:
            self.loop.emergency_now()
        except BackendError as exc:
            log.error("emergency: %s", exc)
        self.log.event(Event(self.clock(), "command", "emergency (key)"))

    def _on_perceived(self, frame: Frame, record: FrameRecord) -> None:
        self.log.frame(record, None if self._source_video else frame.image)
        if not self._record_units:
            self.recorder.offer(frame.image, frame.t)
        self._frame_times.append(record.done_t)
        if record.gesture is not None:
            self.log.event(Event(record.t, "gesture", f"recognised {record.gesture}", {"name": record.gesture}))
        if self.feed is not None:
            self.feed.offer(frame.image, record)

    def _on_warning(self, note: WarningNote) -> None:
        (self._warnings.cleared if note.cleared else self._warnings.add)(note.text)
        if note.line is not None:
            self.log.event(Event(self.clock(), "warning", note.line))

    # --- running ------------------------------------------------------------------------------

    def run(self, announce: Callable[[str], None] | None = None) -> FlightResult:
        """Blocks until the flight ends; announce(url) once the HUD serves (the token is in the URL)."""
        self._announce = announce
        started = self._started_t = self.clock()
        self.log.event(Event(started, "start", f"fly --backend {self.options.backend} --source {self.options.source}"))
        reason, code = "ended", 0
        try:
            self._start()
            self._fly(started)
        except VehicleUnreachable as exc:  # never connected: nothing to stop, no failsafe to speak of
            reason, code = f"never connected: {exc}", exc.exit_code
        except _Stop as stop:
            reason, code = stop.reason, stop.code
            self._stop_safely(stop)
        except Exception as exc:  # noqa: BLE001 - a crash in the loop itself: stop motion, then report
            log.exception("control loop crashed")
            reason, code = f"control loop crashed: {type(exc).__name__}: {exc}", 1
            self._stop_safely(_Stop(reason, code))
        finally:
            self._shutdown()
        self.log.event(Event(self.clock(), "stop", reason, {"code": code}))
        self.log.close()
        return FlightResult(code, reason, self.log.path, self.worker.frames, self._ticks, self.clock() - started,
                            tuple(self._latencies))

    def _start(self) -> None:
        share_the_cores(self.config.app)
        self.warnings.attach()
        self.runner.start()
        if self.server is not None:
            self._start_hud()
        try:
            self.backend.connect()
        except BackendError as exc:
            raise connect_error(self.options.backend, self.config, self.options.connect, exc) from exc
        self._telemetry = self.backend.telemetry()
        self.worker.start()

    def _bind_hud(self) -> None:
        self.feed, self.server = open_hud(self.config.app, self.options.hud_host, self.options.hud_port, self.press)

    def _bind_foxglove(self) -> None:
        host = self.options.foxglove_host or self.config.app.foxglove_host
        try:
            self.live = LiveServer(self.log.context, host, self.options.foxglove_port or 0)
        except Exception:
            self._close_hud()
            raise
        log.info("Foxglove: open a connection to %s", self.live.url)

    def _close_hud(self) -> None:
        if self.server is not None:
            self.server.close()
        if self.feed is not None:
            self.feed.close()

    def _start_hud(self) -> None:
        assert self.server is not None
        self.server.start()
        self.hud_url = self.server.url
        if self._announce is not None:
            self._announce(self.hud_url)

    def _fly(self, started: float) -> None:
        period = 1.0 / self.config.app.control_hz
        next_tick = self.clock()
        while True:
            self._check_faults(started)
            self._tick()
            next_tick += period
            wait = next_tick - self.clock()
            if wait > 0:
                self._sleep(wait)
            else:
                next_tick = self.clock()  # late (a loaded machine): tick now, do not burst to catch up

    def _check_faults(self, started: float) -> None:
        if self.loop.commander.phase is Phase.TAKEN_OVER:
            raise _Stop(f"the vehicle was taken over: {self._taken_over()}", 1, hands_off=True)
        if self._interrupts:
            raise _Stop("interrupted (Ctrl-C)", 130, urgent=self._interrupts > 1)
        if self.worker.failure:
            raise _Stop(self.worker.failure, 1)
        if not self._link_alive():
            raise _Stop(f"the link to the {self.options.backend} vehicle was lost", 1)
        if self.loop.commander.quit_asked and not self._airborne():
            raise _Stop("quit (Esc)", 0)
        if self.worker.source_ended and not self.worker.is_alive():
            if not self.source.recording:
                raise _Stop(f"the camera stopped: {self.source.stats().failure or 'no more frames'}", 1)
            if self._last is None or self._last.maneuver is None:  # else: the maneuver it asked for ends first
                raise _Stop("the recording ended", 0)
        if self.options.duration_s is not None and self.clock() - started >= self.options.duration_s:
            raise _Stop(f"duration of {self.options.duration_s:g} s reached", 0)

    def _airborne(self) -> bool:
        return self._telemetry is not None and (self._telemetry.in_air or self._telemetry.armed)

    def _link_alive(self) -> bool:
        return self._telemetry is not None and self._telemetry.link_alive

    def _taken_over(self) -> str | None:
        """Why the bridge says the vehicle is no longer ours to command (a pilot took over), if it does."""
        return self._telemetry.taken_over if self._telemetry is not None else None

    def _tick(self) -> None:
        now = self.clock()
        keys = self.keys.drain()
        newest = self.worker.newest()
        asked_takeoff = self._takeoff_pending and self._takeoff_due(newest, now)
        self._takeoff_pending = self._takeoff_pending and not asked_takeoff
        observation = newest[1].observation if newest is not None else None
        try:
            out, telemetry = self.loop.tick(now, observation, keys, Command.TAKEOFF if asked_takeoff else None)
        except BackendError as exc:
            raise _Stop(f"the vehicle link failed: {exc}", 1) from None
        self._telemetry = telemetry
        if isinstance(self.source, PacedSource) and self.source.still and (
                telemetry.in_air or now - self._started_t >= self.config.app.takeoff_wait_s):
            self.source.play()
        cause = "--takeoff" if asked_takeoff and out.command is Command.TAKEOFF else "key" if keys else out.reason
        self._note_output(out, cause, newest[0] if newest is not None else None, now)
        if observation is not None and observation.t != self._last_obs_t:
            self._last_obs_t = observation.t
            self._latencies.append((observation.t, (self.clock() - observation.t) * 1000.0))
        self._note_changes(out, now)
        self._note_recording(out, telemetry, now)
        self.log.tick(TickRecord(now, observation, tuple(k.value for k in keys), telemetry, out))
        if self._poses is not None:
            poses = self._poses()
            if poses is not None:
                self.log.pose(now, *poses)
        self.warnings.clear_due()
        self.log.flush_if_due()
        self._ticks += 1
        if self.feed is not None:
            self.feed.set_state(self._hud_state(out, telemetry, newest[1] if newest is not None else None))

    def _takeoff_due(self, newest: tuple[Frame, FrameRecord] | None, now: float) -> bool:
        """The headless takeoff is asked once the camera shows a frame young enough for the supervisor
        (the first one can take a while to perceive on a slow machine), or after app.takeoff_wait_s
        anyway, so that a camera that never delivers gets its refusal and its reason."""
        fresh = newest is not None and now - newest[0].t <= self.config.safety.takeoff_frame_max_age_s
        return fresh or now - self._started_t >= self.config.app.takeoff_wait_s

    def _note_output(self, out: ControlOutput, cause: str, frame: Frame | None, now: float) -> None:
        self._note_rulings(out.rulings, cause, now)
        self._photo_wanted = self._photo_wanted or out.photo
        if self._photo_wanted and frame is not None:  # before the first frame, the photo waits for it
            self._photo_wanted = False
            path = save_photo(self.out_dir, frame.image)
            if path is not None:
                self._photo = {"path": str(path), "t": now}
                self.log.event(Event(now, "photo", str(path), {"frame": frame.index}))

    def _note_rulings(self, rulings: tuple[Ruling, ...] | list[Ruling], cause: str, now: float) -> None:
        """The commander's rulings in the log (the loop already told the console, and so the HUD)."""
        for ruling in rulings:
            if ruling.verdict is Verdict.REFUSE:
                self.log.event(Event(now, "refusal", ruling.text))
            elif ruling.send is not None:
                self.log.event(Event(now, "command", ruling.send.value, {"reason": cause, "ruling": ruling.text}))

    def _note_changes(self, out: ControlOutput, now: float) -> None:
        last = self._last
        if last is None or last.mode is not out.mode:
            self.log.event(Event(now, "mode", out.mode.value))
        if out.started is not None:
            self._last_gesture = {"name": out.started, "t": now}
            self.log.event(Event(now, "maneuver", f"{out.started} started", {"gesture": out.started}))
        self._last = out

    def _note_recording(self, out: ControlOutput, telemetry: Telemetry, now: float) -> None:
        """Video or V toggles the video; a landing (in the air, then not) ends it."""
        landed = self._was_in_air and not telemetry.in_air
        self._was_in_air = telemetry.in_air
        if out.record and not self.recorder.recording:
            path = self.recorder.start(now)
            self.log.request_keyframe()  # the video starts at a keyframe: the next picture, not in keyframe_s
            self.log.event(Event(now, "recording", f"started {path}", {"path": str(path)}))
        elif out.record or (landed and self.recorder.recording):
            self._stop_recording("V or Video" if out.record else "landed")

    def _stop_recording(self, why: str, wait: bool = False) -> None:
        """Ends the video; its encoder finishes the file on its own thread (wait: until it has,
        as the flight's end must before the log closes), then the log says so."""
        recording = self.recorder.stop()
        if recording is None:
            return
        stopped_t = self.clock()

        def finished() -> None:
            recording.wait()
            self.log.event(Event(stopped_t, "recording", f"stopped {recording.path} ({why})",
                                 {"path": str(recording.path), "frames": recording.frames, "dropped": recording.dropped,
                                  "reason": why, "failure": recording.failure}))

        if wait:
            finished()
        else:
            self._finishing.append(threading.Thread(target=finished, name="video-finish", daemon=True))
            self._finishing[-1].start()

    def _hud_state(self, out: ControlOutput, telemetry: Telemetry, record: FrameRecord | None) -> dict:
        times = self._frame_times
        fps = (len(times) - 1) / (times[-1] - times[0]) if len(times) > 1 and times[-1] > times[0] else 0.0
        return hud_state(out, telemetry, record, now=self.clock(), backend=self.options.backend, fps=fps,
                         latency_ms=self._latencies[-1][1] if self._latencies else None,
                         last_gesture=self._last_gesture, warnings=self._warnings.as_json(),
                         photo=self._photo, fault=self._fault, recording_s=elapsed_s(self.recorder, self.clock()))

    # --- stopping -----------------------------------------------------------------------------

    def _stop_safely(self, stop: _Stop) -> None:
        """Hover, then land (or hover on, as configured), whatever stopped the flight."""
        self._fault = None if stop.code == 0 else stop.reason
        now = self.clock()
        self.log.event(Event(now, "fault" if stop.code else "stop", stop.reason, {"code": stop.code}))
        if stop.hands_off:
            log.error("%s: sending it nothing more", stop.reason)
            return
        if stop.code:
            log.error("%s: stopping the vehicle", stop.reason)
        self.log.event(Event(now, "command", "hold", {"reason": stop.reason}))
        self._hover(0.0 if stop.urgent else self.config.app.fault_hold_s)
        if self.config.app.on_fault == "hold" and stop.code:
            self._hover_until_operator_lands()
            return
        if not self._wait_for_link() or self._taken_over():
            return
        if self._airborne():
            ruling = self.loop.request(Request.FAULT_LAND, self.clock())
            self._note_rulings([ruling], stop.reason, self.clock())
            if self.loop.commander.phase is Phase.LANDING:  # this land, or one already under way
                self._hover_while(lambda: not self.runner.idle or self._airborne(), LAND_WAIT_S)

    def _hover(self, seconds: float) -> None:
        self._hover_while(lambda: True, seconds)

    def _wait_for_link(self) -> bool:
        """Hover on (zero setpoints, for the moment it hears us) until a lost link is back, within
        LINK_WAIT_S; False if it is not back."""
        self._hover_while(lambda: not self._link_alive(), LINK_WAIT_S)
        if self._link_alive():
            return True
        log.error("no link to the vehicle for %g s more: left to its own failsafe", LINK_WAIT_S)
        self.log.event(Event(self.clock(), "fault", "link not back: left to the vehicle's own failsafe"))
        return False

    def _hover_until_operator_lands(self) -> None:
        log.error("holding position: land with L or Space on the HUD")
        self._hover_while(lambda: not self.loop.commander.quit_asked and self._airborne(), float("inf"), operator=True)

    def _hover_while(self, keep_going: Callable[[], bool], limit_s: float, operator: bool = False) -> None:
        """Send zero setpoints at the control rate while keep_going() and within limit_s; the HUD
        keeps its state and (with operator) the keys land or stop the motors."""
        period = 1.0 / self.config.app.control_hz
        end = self.clock() + limit_s
        while self.clock() < end and keep_going():
            try:
                self.backend.hold()
                self._telemetry = self.backend.telemetry()
            except BackendError as exc:
                log.error("while stopping: %s", exc)
                return
            self._note_rulings(self.loop.follow(self.clock(), self._telemetry), "stopping", self.clock())
            self._log_stopping_tick(self._telemetry)
            if operator:
                self._operator_keys()
            self.log.flush_if_due()
            if self.feed is not None and self._last is not None:
                self.feed.set_state(self._hud_state(dataclasses.replace(self._last, setpoint=HOVER),
                                                    self._telemetry, None))
            self._sleep(period)

    def _log_stopping_tick(self, telemetry: Telemetry) -> None:
        """The stop's hover and land are ticks in the log too (marked, so replay leaves them out):
        the flight's review runs to the vehicle on the ground."""
        now = self.clock()
        hover = dataclasses.replace(HOVER, t=now)
        mode = self._last.mode if self._last is not None else self.options.mode
        self.log.tick(TickRecord(now, None, (), telemetry, ControlOutput(hover, hover, mode, Action.HOVER, "stopping"),
                                 stopping=True))

    def _operator_keys(self) -> None:
        for key in self.keys.drain():
            if key in (Key.LAND, Key.QUIT):  # either ends the hold: the operator has the vehicle
                self._note_rulings([self.loop.request(Request.QUIT, self.clock())], "key", self.clock())

    def _shutdown(self) -> None:
        self._stop_recording("the flight ended", wait=True)  # land, fault, Ctrl-C or a crash of the loop: a whole file
        for thread in self._finishing:
            thread.join()
        if self.worker.ident is not None:
            self.worker.stop()
        else:  # the flight ended before perception started (the vehicle never answered)
            self.source.close()
        self.runner.stop(timeout=1.0)
        self._close_hud()
        if self.live is not None:
            self.live.close()
        try:
            self.backend.close()
        except BackendError as exc:
            log.error("closing the vehicle link: %s", exc)
        self.warnings.detach()
