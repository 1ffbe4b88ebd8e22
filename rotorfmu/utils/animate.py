"""``rotorpy.utils.animate``: a 3-D animation of a flight, saved headless to mp4 or gif.

:func:`animate` takes RotorPy's arguments. Frames are drawn at 30 per second of flight
time (real time); each shows the world's bounds and blocks, the path flown so far, the
vehicle (arms, rotor discs, its body z axis) and, with ``animate_wind``, the wind as an
arrow scaled to at most 1 m. ``.mp4`` files are written with the ffmpeg that the
``imageio-ffmpeg`` package ships (or one on the PATH), ``.gif`` files with pillow.
"""

import shutil
from pathlib import Path

import numpy as np

from ..errors import UserError

RENDER_FPS = 30
WRITERS = (".mp4", ".gif")


def frame_indices(time, fps=RENDER_FPS):
    """Indices into ``time`` of the samples nearest each frame time 0, 1/fps, ... (the first always kept)."""
    time = np.asarray(time, dtype=float)
    if len(time) == 0 or time[-1] <= time[0]:
        return np.zeros(1, dtype=int)
    frames = np.arange(time[0], time[-1] + 0.5 / fps, 1.0 / fps)
    return np.unique(np.clip(np.searchsorted(time, frames), 0, len(time) - 1))


def _ffmpeg():
    path = shutil.which("ffmpeg")
    if path:
        return path
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    return imageio_ffmpeg.get_ffmpeg_exe()


def _writer(filename, fps):
    from matplotlib import animation, rcParams

    suffix = Path(filename).suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        exe = _ffmpeg()
        if exe is None:
            raise UserError(f"{filename}: no ffmpeg to write mp4 (pip install imageio-ffmpeg), or save a .gif")
        rcParams["animation.ffmpeg_path"] = exe
        return animation.FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
    raise UserError(f"{filename}: an animation is saved as {' or '.join(WRITERS)}")


def _limits(world, position):
    if world is not None:
        bounds = np.asarray(world.world["bounds"]["extents"], dtype=float)
        low, high = bounds[0::2], bounds[1::2]
    else:
        low, high = position.min(axis=(0, 1)) - 0.5, position.max(axis=(0, 1)) + 0.5
    centre, half = 0.5 * (low + high), 0.5 * float(np.max(high - low))
    return centre - half, centre + half


def animate(
    time,
    position,
    rotation,
    wind,
    animate_wind,
    world,
    filename=None,
    blit=False,
    show_axes=True,
    close_on_finish=False,
    **ignored,
):
    """Animate a flight (RotorPy's signature); save it to ``filename`` (.mp4 or .gif) if given.

    Parameters
    ----------
    time : array_like, shape (N,)
        s.
    position : array_like, shape (N, 3) or (N, M, 3)
        World positions of M vehicles, m.
    rotation : array_like, shape (N, 3, 3) or (N, M, 3, 3)
        Body-to-world rotation matrices.
    wind : array_like, shape (N, 3) or (N, M, 3)
        World wind, m/s.
    animate_wind : bool
        Draw the wind arrow.
    world : World or None
        Drawn (bounds and blocks) and sets the axes; a RotorPy World is taken as its data.
    filename : str or Path, optional
        Where to save; None only builds the animation (shown if the backend is interactive).
    blit, show_axes, close_on_finish : bool
        RotorPy's options: blitting, axes shown, figure closed after saving.
    **ignored
        RotorPy's camera-panel arguments, accepted and not drawn.

    Returns
    -------
    matplotlib.animation.FuncAnimation

    Raises
    ------
    UserError
        For arrays of inconsistent shapes, or a file suffix other than .mp4 or .gif.
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    from ..world import World
    from .shapes import Quadrotor

    time = np.asarray(time, dtype=float).reshape(-1)
    position, rotation, wind = (np.asarray(a, dtype=float) for a in (position, rotation, wind))
    if position.ndim == 2:
        position, rotation, wind = position[:, None], rotation[:, None], wind[:, None]
    n, m = len(time), position.shape[1] if position.ndim == 3 else 0
    if position.shape != (n, m, 3) or rotation.shape != (n, m, 3, 3) or wind.shape != (n, m, 3):
        raise UserError(
            f"animate: time {time.shape}, position {position.shape}, rotation {rotation.shape}, "
            f"wind {wind.shape}; expected (N,), (N, M, 3), (N, M, 3, 3), (N, M, 3)"
        )
    if world is not None and not isinstance(world, World):
        world = World(world.world)
    writer = None if filename is None else _writer(filename, RENDER_FPS)
    peak = float(np.max(np.linalg.norm(wind, axis=-1))) if wind.size else 0.0
    arrows = wind / peak if peak > 0 else wind
    index = frame_indices(time)

    fig = plt.figure("Animation" if filename is None else str(filename), figsize=(6.4, 6.4))
    fig.clear()
    ax = fig.add_subplot(projection="3d")
    low, high = _limits(world, position)
    if world is not None:
        world.draw(ax)
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_zlim(low[2], high[2])
    ax.set_xlabel("x, m")
    ax.set_ylabel("y, m")
    ax.set_zlabel("z, m")
    if not show_axes:
        ax.set_axis_off()
    size = 0.05 * float(np.max(high - low))
    colours = [f"C{i % 10}" for i in range(m)]
    vehicles = [Quadrotor(ax, arm_length=size, rotor_radius=0.6 * size, wind=animate_wind, color=c) for c in colours]
    paths = [ax.plot([], [], [], color=c, lw=1, alpha=0.8)[0] for c in colours]
    title = ax.set_title("")

    def draw(frame):
        k = index[frame]
        artists = [title]
        for j, (vehicle, path) in enumerate(zip(vehicles, paths)):
            artists += vehicle.transform(position[k, j], rotation[k, j], arrows[k, j])
            path.set_data_3d(position[: k + 1, j, 0], position[: k + 1, j, 1], position[: k + 1, j, 2])
            artists.append(path)
        title.set_text(f"t = {time[k]:.2f} s")
        return artists

    animation = FuncAnimation(fig, draw, frames=len(index), interval=1000.0 / RENDER_FPS, blit=blit, repeat=False)
    if filename is not None:
        animation.save(str(filename), writer=writer, dpi=80)
        if close_on_finish:
            plt.close(fig)
    return animation


def default_animation_file(fname=None):
    """Where ``Environment.run(animate_bool=True, fname=...)`` saves: ``fname`` (.mp4 appended without a
    suffix), else ``rotorfmu_animation.mp4`` (``.gif`` if no ffmpeg is available)."""
    if fname:
        return str(fname) if Path(str(fname)).suffix.lower() in WRITERS else f"{fname}.mp4"
    return "rotorfmu_animation.mp4" if _ffmpeg() else "rotorfmu_animation.gif"


def animate_results(result, world=None, filename="rotorfmu_animation.mp4", animate_wind=False, index=0):
    """Animate a results dict of :meth:`rotorfmu.Environment.run` and save it; returns the file's path."""
    from scipy.spatial.transform import Rotation

    state = result["state"]
    rotation = Rotation.from_quat(state["q"]).as_matrix()
    animate(
        result["time"],
        state["x"],
        rotation,
        state["wind"],
        animate_wind,
        world,
        filename=filename,
        close_on_finish=True,
    )
    return str(filename)


def animate_master_results(results, filename, world=None, vehicle="vehicle", wind="wind", animate_wind=True):
    """Animate a :class:`rotorfmu.cosim.results.Results` of a system with a vehicle's ``x`` and ``q`` recorded.

    Parameters
    ----------
    results : rotorfmu.cosim.results.Results
    filename : str or Path
        .mp4 or .gif.
    world : World, optional
    vehicle, wind : str
        Component names of the vehicle (``x[1..3]``, ``q[1..4]``) and the wind (``wind[1..3]``, optional).

    Raises
    ------
    UserError
        If the vehicle's position or attitude was not recorded.
    """
    from scipy.spatial.transform import Rotation

    def columns(component, name, n):
        keys = [f"{component}.{name}[{i}]" for i in range(1, n + 1)]
        missing = [k for k in keys if k not in results]
        if missing:
            return None, missing
        return np.column_stack([results[k] for k in keys]), []

    x, missing_x = columns(vehicle, "x", 3)
    q, missing_q = columns(vehicle, "q", 4)
    if x is None or q is None:
        raise UserError(
            f"--animate: the results have no {', '.join(missing_x + missing_q)}; "
            "record the vehicle's position and attitude"
        )
    w, _ = columns(wind, "wind", 3)
    if w is None:
        w, animate_wind = np.zeros_like(x), False
    animate(
        results.time,
        x,
        Rotation.from_quat(q).as_matrix(),
        w,
        animate_wind,
        world,
        filename=filename,
        close_on_finish=True,
    )
    return str(filename)


__all__ = ["animate", "animate_results", "animate_master_results", "default_animation_file", "frame_indices"]
