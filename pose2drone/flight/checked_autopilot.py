"""The MAVLink bridge for `fly --backend px4|ardupilot`: it refuses a vehicle of another autopilot
than the one named."""

from __future__ import annotations

from bridges.base import ConnectFailed
from bridges.mavlink import MavlinkBackend
from bridges.mavlink_protocol import Autopilot
from pose2drone.config import Config


class CheckedAutopilot(MavlinkBackend):
    """The MAVLink bridge that refuses a vehicle of another autopilot than the one named."""

    def __init__(self, config: Config, expected: Autopilot) -> None:
        super().__init__(config.mavlink)
        self._expected = expected

    def connect(self) -> None:
        super().connect()
        if self.autopilot is not self._expected:
            found = self.autopilot.value if self.autopilot else "none"
            self.close()
            raise ConnectFailed(f"--backend {self._expected.value} but the vehicle's autopilot is {found}")
