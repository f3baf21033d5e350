"""`fly --foxglove`: the Foxglove SDK's WebSocket server on the flight log's own SDK context, so
the Foxglove app shows live exactly the channels the log records. Loopback unless told
otherwise, as the HUD: it shows the camera."""

from __future__ import annotations

import foxglove

from pose2drone.flight.errors import FoxgloveUnavailable


class LiveServer:
    def __init__(self, context: foxglove.Context, host: str, port: int) -> None:
        try:
            self._server = foxglove.start_server(name="pose2drone", host=host, port=port, context=context)
        except (RuntimeError, OSError, OverflowError) as exc:  # the SDK's FoxgloveError is a RuntimeError
            raise FoxgloveUnavailable(host, port, exc) from exc
        self.host = host
        self.port = self._server.port

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}"

    def close(self) -> None:
        self._server.stop()
