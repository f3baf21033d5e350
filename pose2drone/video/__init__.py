"""Frame sources behind one interface: webcam, video file, image folder, Tello H.264 over UDP."""

from pose2drone.video.camera import CameraSource
from pose2drone.video.factory import SOURCE_HELP, make_source
from pose2drone.video.file import VideoFileSource
from pose2drone.video.images import ImageSource
from pose2drone.video.source import FrameSource, SourceError, SourceStats
from pose2drone.video.tello import TelloVideoSource

__all__ = [
    "SOURCE_HELP",
    "CameraSource",
    "FrameSource",
    "ImageSource",
    "SourceError",
    "SourceStats",
    "TelloVideoSource",
    "VideoFileSource",
    "make_source",
]
