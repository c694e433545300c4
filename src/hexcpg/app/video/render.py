"""Render a recorded walk to MP4, after the physics, from its saved states.

On a CPU (Mesa llvmpipe) shadows, reflections and multisampling dominate a
frame's cost; the "fast" look turns them off, "high" keeps MuJoCo's defaults.
"""
from __future__ import annotations

import os
import queue
import signal
import subprocess
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...core.errors import HexcpgError
from ...core.progress import bar_disabled
from .overlay import TextOverlay
from ...core.trajectory import Trajectory
from ...core.lazy import lazy_import

mujoco = lazy_import("mujoco")


@dataclass(frozen=True)
class RenderSettings:
    width: int = 640
    height: int = 480
    quality: str = "fast"  # fast | high

    def apply(self, model: mujoco.MjModel) -> None:
        """Model-side settings, needed before a Renderer is made (the
        offscreen framebuffer at least the frame's size: any --width and
        --height the options allow)."""
        model.vis.quality.offsamples = 0 if self.quality == "fast" else 4
        model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), self.width)
        model.vis.global_.offheight = max(int(model.vis.global_.offheight), self.height)

    def apply_scene(self, scene: mujoco.MjvScene) -> None:
        fast = self.quality == "fast"
        scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = not fast
        scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = not fast
        scene.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = not fast


def make_renderer(model: mujoco.MjModel, settings: RenderSettings) -> mujoco.Renderer:
    settings.apply(model)
    return mujoco.Renderer(model, height=settings.height, width=settings.width, max_geom=12000)


def follow_camera(target: np.ndarray) -> mujoco.MjvCamera:
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = [target[0], target[1], 0.05]
    cam.distance, cam.azimuth, cam.elevation = 1.3, 130.0, -28.0
    return cam


def frame_states(traj: Trajectory, n_frames: int, dt_frame: float) -> np.ndarray:
    """qpos at each frame time, interpolated between samples (quaternion renormalised)."""
    tf = np.minimum(np.arange(n_frames) * dt_frame, traj.t[-1])
    q = np.column_stack([np.interp(tf, traj.t, traj.qpos[:, j]) for j in range(traj.qpos.shape[1])])
    q[:, 3:7] /= np.linalg.norm(q[:, 3:7], axis=1, keepdims=True)
    return q


_RGBA = np.array((0.85, 0.1, 0.1, 1.0), dtype=np.float32)
_Z3, _EYE = np.zeros(3), np.eye(3).ravel()


#: The feet's pens, one colour per leg in the body's order (the hexapod: LF, LM, LR, RF, RM, RR), cycled.
FOOT_RGBA = np.array([(0.12, 0.47, 0.71, 1), (1.0, 0.5, 0.05, 1), (0.17, 0.63, 0.17, 1),
                      (0.58, 0.4, 0.74, 1), (0.55, 0.34, 0.29, 1), (0.89, 0.47, 0.76, 1)], dtype=np.float32)


def add_trail(scene: mujoco.MjvScene, points: np.ndarray, width: float = 4.0, rgba=_RGBA) -> None:
    """A pen: line segments through ``points`` (lines, not capsules: they
    cost almost nothing to draw)."""
    for a, b in zip(points[:-1], points[1:]):
        add_segment(scene, a, b, width, rgba)


def add_segment(scene: mujoco.MjvScene, a, b, width: float, rgba) -> None:
    if scene.ngeom >= scene.maxgeom:
        return
    g = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_LINE, _Z3, _Z3, _EYE, rgba)
    mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_LINE, width, a, b)
    scene.ngeom += 1


#: Half the length of a footprint's bar [m].
MARK_HALF = 0.015


def stance_marks(traj: Trajectory, ground_height) -> list[tuple[float, int, np.ndarray, np.ndarray]]:
    """The feet's pens: a short bar across the path on the ground where each
    stance (a run of contact) of each leg stood, from the moment it touched
    down: the footprints that draw the gait pattern.  Items (time, leg, a,
    b), one geom each (every geom costs Python time per frame)."""
    marks = []
    for leg in range(traj.contact.shape[1]):
        c = traj.contact[:, leg] > 0.5
        edges = np.flatnonzero(np.diff(np.concatenate([[0], c.astype(int), [0]])))
        for i0, i1 in zip(edges[::2], edges[1::2]):
            centre = traj.foot_pos[i0:i1, leg].mean(axis=0)
            centre[2] = float(ground_height(np.array([centre[0]]))[0]) + 0.003
            d = np.array([0.0, MARK_HALF, 0.0])
            marks.append((float(traj.t[i0]), leg, centre - d, centre + d))
    marks.sort(key=lambda m: m[0])
    return marks


def trail_points(traj: Trajectory, ground_height, spacing: float = 0.02) -> np.ndarray:
    """Path points at least ``spacing`` apart, on the ground under the body."""
    p = traj.pos[:, :2]
    keep = [0]
    for i in range(1, len(p)):
        if np.hypot(*(p[i] - p[keep[-1]])) >= spacing:
            keep.append(i)
    k = np.array(keep)
    z = ground_height(p[k, 0]) + 0.002
    return np.column_stack([p[k], z]), traj.t[k]


class Encoder:
    """H.264 through imageio-ffmpeg's ffmpeg, fed raw RGB frames on a pipe.

    ffmpeg runs at a lower scheduling priority: on a small CPU machine the
    software renderer then keeps the cores and the encoder fills the gaps."""

    def __init__(self, path: Path, width: int, height: int, fps: float):
        import imageio_ffmpeg

        cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24",
               "-s", f"{width}x{height}", "-r", f"{fps:g}", "-i", "-", "-an", "-c:v", "libx264",
               "-preset", "ultrafast", "-tune", "zerolatency", "-threads", "1", "-pix_fmt", "yuv420p", "-movflags", "+faststart",
               str(Path(path).resolve())]  # absolute: a name starting with '-' is no ffmpeg option
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE,
                                     preexec_fn=(lambda: os.nice(10)) if hasattr(os, "nice") else None)

    def append_data(self, frame: np.ndarray) -> None:
        self.proc.stdin.write(np.ascontiguousarray(frame, dtype=np.uint8).tobytes())

    def close(self) -> None:
        """Finish the file; a failed ffmpeg is a HexcpgError with its message."""
        try:
            if self.proc.stdin and not self.proc.stdin.closed:
                self.proc.stdin.close()
        except OSError:  # ffmpeg already gone: its exit status says why
            pass
        err = self.proc.stderr.read().decode(errors="replace") if self.proc.stderr else ""
        if self.proc.wait() != 0:
            msg = " ".join(err.split())[:300] or f"exit status {self.proc.returncode}"
            if self.proc.returncode == -signal.SIGXFSZ:
                msg = "the file size limit (ulimit -f) was reached"
            raise HexcpgError(f"ffmpeg failed to encode the video: {msg}")


def render_video(model: mujoco.MjModel, traj: Trajectory, path: Path, *, fps: float = 30.0,
                 playback_speed: float = 1.0, settings: RenderSettings = RenderSettings(),
                 ground_height=lambda x: np.zeros_like(x), progress: bool = False, body_rgba=None,
                 label=None) -> dict:
    """Write ``path`` (H.264 MP4); returns frame count and ms per frame.
    The body's pen and the feet's (a footprint per stance) grow as it walks.
    ``body_rgba(t)``, if given, colours the body over time (a schedule's
    gaits); ``label(t)``, if given, is a line of text drawn on each frame."""
    from tqdm import tqdm

    t_setup = time.perf_counter()
    duration = traj.t[-1] - traj.t[0]
    dt_frame = playback_speed / fps
    n_frames = int(round(duration / dt_frame)) + 1
    qs = frame_states(traj, n_frames, dt_frame)
    pts, pts_t = trail_points(traj, ground_height)
    marks = stance_marks(traj, ground_height)
    mark_t = np.array([m[0] for m in marks])
    overlay = TextOverlay() if label is not None else None
    renderer = make_renderer(model, settings)
    settings.apply_scene(renderer.scene)
    data = mujoco.MjData(model)
    torso = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "torso")
    rgba0 = model.geom_rgba[torso].copy()
    path = Path(path)
    tmp = path.with_name(path.stem + ".tmp.mp4")
    writer = Encoder(tmp, settings.width, settings.height, fps)
    render_s = 0.0
    # Encoding runs in its own thread (the pipe to ffmpeg releases the GIL),
    # overlapping the next frame's rendering.
    frames: queue.Queue = queue.Queue(maxsize=8)
    failed: list[BaseException] = []

    def encode():
        # On a write error (ffmpeg died: disk full, bad output) keep draining
        # the queue so the renderer never blocks on it; the error surfaces there.
        while (f := frames.get()) is not None:
            if not failed:
                try:
                    writer.append_data(f)
                except BaseException as e:  # noqa: BLE001 - re-raised in the main thread
                    failed.append(e)

    encoder = threading.Thread(target=encode, daemon=True)
    encoder.start()
    try:
        setup_s = time.perf_counter() - t_setup
        t_loop = time.perf_counter()
        for i in tqdm(range(n_frames), disable=bar_disabled(progress), leave=False, unit="frame", desc="video"):
            data.qpos[:] = qs[i]
            mujoco.mj_kinematics(model, data)
            if body_rgba is not None:
                model.geom_rgba[torso] = body_rgba(i * dt_frame)
            t0 = time.perf_counter()
            renderer.update_scene(data, camera=follow_camera(qs[i, :3]))
            settings.apply_scene(renderer.scene)
            add_trail(renderer.scene, pts[pts_t <= i * dt_frame + 1e-9])
            for k in range(int(np.searchsorted(mark_t, i * dt_frame + 1e-9, side="right"))):
                _t, leg, a, b = marks[k]
                add_segment(renderer.scene, a, b, 5.0, FOOT_RGBA[leg % len(FOOT_RGBA)])
            frame = renderer.render()
            if overlay is not None:
                overlay.draw(frame, label(i * dt_frame))  # render() returns a new array
            render_s += time.perf_counter() - t0
            if failed:
                break
            frames.put(frame)
        frames.put(None)
        encoder.join()
        loop_s = time.perf_counter() - t_loop
        t_close = time.perf_counter()
        writer.close()  # raises if ffmpeg failed
        if failed:
            raise HexcpgError(f"writing the video failed: {failed[0]}")
    except BaseException:
        if encoder.is_alive():
            frames.put(None)
            encoder.join(timeout=10)
        try:
            writer.close()
        except HexcpgError:
            pass
        tmp.unlink(missing_ok=True)
        raise
    finally:
        renderer.close()
        model.geom_rgba[torso] = rgba0
    tmp.replace(path)
    return {"frames": n_frames, "fps": fps, "width": settings.width, "height": settings.height,
            "playback_speed": playback_speed, "quality": settings.quality,
            "render_ms_per_frame": round(1e3 * render_s / n_frames, 3),
            "frame_ms": round(1e3 * loop_s / n_frames, 3),
            "setup_and_finish_s": round(setup_s + time.perf_counter() - t_close, 3)}


def render_still(model: mujoco.MjModel, traj: Trajectory, t: float, *, settings: RenderSettings = RenderSettings(),
                 ground_height=lambda x: np.zeros_like(x)) -> np.ndarray:
    """One frame at time ``t`` [s] as the video draws it (follow camera, the
    body's pen and the feet's marks so far): an RGB array, e.g. for a
    picture at a higher resolution than the video's."""
    k = int(np.clip(np.searchsorted(traj.t, t), 0, len(traj.t) - 1))
    pts, pts_t = trail_points(traj, ground_height)
    renderer = make_renderer(model, settings)
    try:
        data = mujoco.MjData(model)
        data.qpos[:] = traj.qpos[k]
        mujoco.mj_kinematics(model, data)
        renderer.update_scene(data, camera=follow_camera(traj.qpos[k, :3]))
        settings.apply_scene(renderer.scene)
        add_trail(renderer.scene, pts[pts_t <= traj.t[k] - traj.t[0] + 1e-9])
        for mark_t, leg, a, b in stance_marks(traj, ground_height):
            if mark_t <= traj.t[k] - traj.t[0] + 1e-9:
                add_segment(renderer.scene, a, b, 5.0, FOOT_RGBA[leg % len(FOOT_RGBA)])
        return renderer.render()
    finally:
        renderer.close()
