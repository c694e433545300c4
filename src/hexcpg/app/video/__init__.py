"""Offscreen rendering of recorded walks (MuJoCo renderer + ffmpeg)."""
from .render import RenderSettings, render_video

__all__ = ["RenderSettings", "render_video"]
