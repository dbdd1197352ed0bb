"""What a reader of a figure would call broken, found generically from what matplotlib draws.

``figure_problems(fig)`` draws the figure once through the Agg renderer, recording every text,
path, marker and path collection handed to it, and returns a sentence for each of:

- a text (title, label, tick label, legend entry, annotation) whose window extent leaves the
  canvas, or that is clipped by the box it is drawn in;
- two texts of the layout (titles, axis and tick labels, legends) drawn over one another, or
  one over another plot's frame (a colour bar drawn over an axis label);
- data drawn inside a clip box (an axes) that reaches past it: a line's vertices or a patch's
  outline beyond the box, a marker (scatter or line marker) not wholly inside it;
- on 3-D axes, a line or scatter point outside the axes' x, y, z limits (3-D axes do not clip);
- a colour bar separated from the plot it belongs to by a wide blank gap.

Nothing here knows which figure it is looking at.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator
from unittest import mock

import numpy as np

TOLERANCE_PX = 1.0  # antialiasing and rounding: a vertex on the box's edge is inside it
COLORBAR_GAP = 0.06  # largest blank gap between a plot and its colour bar, as a fraction of the figure's width


@dataclass
class _Drawn:
    """What one draw of a figure handed to the renderer, in display pixels."""

    texts: list = field(default_factory=list)  # (text, its extent, clip box or None, its rectangle's corners)
    shapes: list = field(default_factory=list)  # (what, extents (k, 4) as x0, y0, x1, y1, clip box)


def _clip_box(gc: Any) -> Any:
    box = gc.get_clip_rectangle()
    return None if box is None else box.frozen()


def _extent(path: Any) -> np.ndarray:
    """[x0, y0, x1, y1] of a path already in pixels (NaN vertices, gaps in a line, left out)."""
    from matplotlib.path import Path

    codes = path.codes
    if codes is not None and np.isin(codes, [Path.CURVE3, Path.CURVE4]).any():
        b = path.get_extents()  # the curves' own extent, not their control points'
        return np.array([b.x0, b.y0, b.x1, b.y1])
    xy = path.vertices if codes is None else path.vertices[np.isin(codes, [Path.MOVETO, Path.LINETO])]
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    return np.r_[xy.min(axis=0), xy.max(axis=0)] if len(xy) else np.full(4, np.nan)


def _corners(text: Any, renderer: Any) -> np.ndarray:
    """The corners (4, 2) of the rectangle a text covers, turned with it (a turned text's
    extent is the larger, upright box around that rectangle)."""
    box = text.get_window_extent(renderer)
    angle = text.get_rotation()
    text.set_rotation(0.0)
    try:
        flat = text.get_window_extent(renderer)
    finally:
        text.set_rotation(angle)
    a = np.radians(angle)
    turn = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    half = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * [flat.width / 2, flat.height / 2]
    return np.array([(box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2]) + half @ turn.T


def _text_recorder(drawn: _Drawn) -> Any:
    """A Text.draw that records each text drawn (its extent measured while it draws: a 3-D
    text is placed only then; a text of several lines reaches the renderer line by line)."""
    from matplotlib.text import Text

    draw = Text.draw

    def recorded(self, renderer):  # noqa: ANN001, ANN202
        if self.get_visible() and self.get_text().strip() and renderer is not None:
            clip = self.get_clip_box() if self.get_clip_on() else None
            drawn.texts.append((self, self.get_window_extent(renderer).frozen(),
                                None if clip is None else clip.frozen(), _corners(self, renderer)))
        return draw(self, renderer)

    return recorded


def _record(renderer: Any, drawn: _Drawn) -> None:
    """Wraps the renderer's drawing calls (some are instance attributes on Agg) to record what
    each draws, where, and inside which clip box."""
    from matplotlib.transforms import Affine2D

    draw_path = renderer.draw_path
    draw_markers, draw_collection = renderer.draw_markers, renderer.draw_path_collection

    def path(gc, p, transform, rgbFace=None):  # noqa: ANN001, ANN202, N803
        box = _clip_box(gc)
        if box is not None and len(p.vertices):
            drawn.shapes.append(("path", _extent(transform.transform_path(p))[None], box))
        return draw_path(gc, p, transform, rgbFace)

    def markers(gc, marker_path, marker_trans, p, trans, rgbFace=None):  # noqa: ANN001, ANN202, N803
        box = _clip_box(gc)
        if box is not None and len(p.vertices):
            shape = _extent(marker_trans.transform_path(marker_path))
            centres = trans.transform(p.vertices)
            drawn.shapes.append(("marker", np.hstack([centres, centres]) + shape, box))
        return draw_markers(gc, marker_path, marker_trans, p, trans, rgbFace)

    def collection(gc, master_transform, paths, all_transforms, offsets, offset_trans, *args, **kwargs):  # noqa: ANN001, ANN202
        box = _clip_box(gc)
        if box is not None and len(paths):
            # as matplotlib draws item k: path k, its own transform, the master transform, then
            # moved to offset k (each list cycled)
            moves = offset_trans.transform(np.asarray(offsets, dtype=float)) if len(offsets) else np.zeros((1, 2))
            count = max(len(paths), len(moves), len(all_transforms))
            extents = []
            for k in range(count):
                t = Affine2D(all_transforms[k % len(all_transforms)]) if len(all_transforms) else Affine2D()
                e = _extent((t + master_transform).transform_path(paths[k % len(paths)]))
                extents.append(e + np.tile(moves[k % len(moves)], 2))
            drawn.shapes.append(("marker" if len(offsets) > 0 and np.any(offsets) else "path", np.array(extents), box))
        return draw_collection(gc, master_transform, paths, all_transforms, offsets, offset_trans, *args, **kwargs)

    renderer.draw_path = path
    renderer.draw_markers, renderer.draw_path_collection = markers, collection


def _draw(fig: Any) -> tuple[_Drawn, Any]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig) if not isinstance(fig.canvas, FigureCanvasAgg) else fig.canvas
    fig.draw_without_rendering()  # the layout engine settles first (constrained layout runs at draw)
    renderer = canvas.get_renderer()
    drawn = _Drawn()
    names = ("draw_path", "draw_markers", "draw_path_collection")
    own = {name: renderer.__dict__[name] for name in names if name in renderer.__dict__}
    _record(renderer, drawn)
    from matplotlib.text import Text

    try:
        with mock.patch.object(Text, "draw", _text_recorder(drawn)):
            fig.draw(renderer)
    finally:  # back to Agg's own methods (some are instance attributes, from its C++ renderer)
        for name in names:
            renderer.__dict__.pop(name, None)
        renderer.__dict__.update(own)
    return drawn, renderer


def _inside(box: Any, extents: np.ndarray) -> np.ndarray:
    """Which [x0, y0, x1, y1] rows lie within ``box`` (to the tolerance)."""
    return ((extents[:, 0] >= box.x0 - TOLERANCE_PX) & (extents[:, 2] <= box.x1 + TOLERANCE_PX)
            & (extents[:, 1] >= box.y0 - TOLERANCE_PX) & (extents[:, 3] <= box.y1 + TOLERANCE_PX))


def _box(b: Any) -> str:
    return f"[{b.x0:.0f}, {b.x1:.0f}] x [{b.y0:.0f}, {b.y1:.0f}] px"


def _text_problems(fig: Any, drawn: _Drawn) -> list[str]:
    out = []
    for text, ext, clip, _ in drawn.texts:
        extent = np.array([[ext.x0, ext.y0, ext.x1, ext.y1]])
        if not _inside(fig.bbox, extent)[0]:
            out.append(f"text {text.get_text()!r} leaves the canvas: its extent {_box(ext)} is not within "
                       f"{_box(fig.bbox)}")
        elif clip is not None and text.get_clip_on() and not _inside(clip, extent)[0]:
            out.append(f"text {text.get_text()!r} is clipped: its extent {_box(ext)} is not within its box {_box(clip)}")
    return out


def _overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two convex quadrilaterals (corners in order) overlap by more than the tolerance
    (separating axes: they are apart when some edge's normal separates their projections)."""
    for quad in (a, b):
        for k in range(4):
            edge = quad[(k + 1) % 4] - quad[k]
            normal = np.array([-edge[1], edge[0]]) / max(float(np.hypot(*edge)), 1e-12)
            pa, pb = a @ normal, b @ normal
            if min(pa.max(), pb.max()) - max(pa.min(), pb.min()) <= TOLERANCE_PX:
                return False
    return True


def _overlap_problems(fig: Any, drawn: _Drawn) -> list[str]:
    """Texts of the layout (titles, axis and tick labels, legends, colour bars) drawn over one
    another; the texts placed at data points (``ax.text``, ``ax.annotate``) are left out: they
    may crowd where the data do."""
    placed = {id(t) for ax in fig.axes for t in ax.texts}
    layout = [(t, c) for t, _, _, c in drawn.texts if id(t) not in placed]
    out = [f"texts {a.get_text()!r} and {b.get_text()!r} overlap" for i, (a, ca) in enumerate(layout)
           for b, cb in layout[i + 1:] if _overlap(ca, cb)]
    # a text over another plot's frame (a 2-D axes or a colour bar: a 3-D axes' box is not its frame)
    for text, corners in layout:
        for ax in fig.axes:
            own = text.axes
            if ax is own or getattr(ax, "name", "") == "3d" or \
                    (own is not None and np.allclose(ax.bbox.bounds, own.bbox.bounds)):  # (a twin axes)
                continue
            b = ax.bbox
            frame = np.array([[b.x0, b.y0], [b.x1, b.y0], [b.x1, b.y1], [b.x0, b.y1]])
            if _overlap(corners, frame):
                out.append(f"text {text.get_text()!r} lies over another plot ({ax.get_ylabel() or ax.get_title() or 'an axes'!r})")
    return out


def _shape_problems(drawn: _Drawn) -> list[str]:
    out = []
    for what, extents, box in drawn.shapes:
        extents = extents[np.all(np.isfinite(extents), axis=1)]
        bad = ~_inside(box, extents)
        if bad.any():
            e = extents[bad][0]
            out.append(f"{what} clipped: {int(bad.sum())} of {len(extents)} drawn past the axes {_box(box)}, e.g. one "
                       f"spanning [{e[0]:.0f}, {e[2]:.0f}] x [{e[1]:.0f}, {e[3]:.0f}] px")
    return out


def _name(artist: Any) -> str:
    label = artist.get_label()
    return f"{type(artist).__name__} {label!r}" if label and not label.startswith("_") else type(artist).__name__


def _data_3d(ax: Any) -> list[tuple[str, np.ndarray]]:
    """(label, points (k, 3)) of the 3-D lines and scatter points drawn in ``ax``."""
    out = []
    for line in ax.get_lines():
        if line.get_visible() and hasattr(line, "get_data_3d"):
            out.append((_name(line), np.column_stack([np.asarray(v, float) for v in line.get_data_3d()])))
    for coll in ax.collections:
        xyz = getattr(coll, "_offsets3d", None)  # (the scatter's data: matplotlib keeps no public accessor)
        if coll.get_visible() and xyz is not None:
            out.append((_name(coll), np.column_stack([np.ravel(np.asarray(v, float)) for v in xyz])))
    return out


def _problems_3d(fig: Any) -> list[str]:
    out = []
    for ax in fig.axes:
        if getattr(ax, "name", "") != "3d":
            continue
        limits = np.array([ax.get_xlim3d(), ax.get_ylim3d(), ax.get_zlim3d()])
        lo, hi = limits.min(axis=1), limits.max(axis=1)
        slack = 1e-9 * (hi - lo)
        for label, xyz in _data_3d(ax):
            xyz = xyz[np.all(np.isfinite(xyz), axis=1)]
            bad = np.any((xyz < lo - slack) | (xyz > hi + slack), axis=1)
            if bad.any():
                out.append(f"3-D {label}: {int(bad.sum())} of {len(xyz)} point(s) outside the axes' limits "
                           f"{limits.round(3).tolist()}, e.g. {xyz[bad][0].round(3).tolist()}")
    return out


def _colorbar_problems(fig: Any, renderer: Any) -> list[str]:
    out = []
    for cax in fig.axes:
        bar = getattr(cax, "_colorbar", None)  # (set by matplotlib on a colour bar's axes)
        parent = getattr(getattr(bar, "mappable", None), "axes", None)
        if bar is None or parent is None or getattr(parent, "name", "") == "3d":
            continue
        # the plot's frame with its ticks and labels, without a legend drawn past it
        mine, theirs = cax.get_tightbbox(renderer), parent.get_tightbbox(renderer, bbox_extra_artists=[])
        gap = max(mine.x0 - theirs.x1, theirs.x0 - mine.x1, 0.0) if bar.orientation == "vertical" else \
            max(mine.y0 - theirs.y1, theirs.y0 - mine.y1, 0.0)
        size = fig.bbox.width if bar.orientation == "vertical" else fig.bbox.height
        if gap > COLORBAR_GAP * size:
            out.append(f"colour bar {cax.get_ylabel() or cax.get_xlabel()!r}: a blank gap of {gap:.0f} px "
                       f"({100 * gap / size:.0f} % of the figure) separates it from its plot")
    return out


def figure_problems(fig: Any) -> list[str]:
    """Every problem found in ``fig`` (an empty list when there is none), each a sentence."""
    drawn, renderer = _draw(fig)
    return [*_text_problems(fig, drawn), *_overlap_problems(fig, drawn), *_shape_problems(drawn), *_problems_3d(fig),
            *_colorbar_problems(fig, renderer)]


@contextlib.contextmanager
def checked_saves() -> Iterator[dict[str, list[str]]]:
    """While open, every ``Figure.savefig`` first checks its figure: {file name: problems}."""
    from matplotlib.figure import Figure

    found: dict[str, list[str]] = {}
    savefig = Figure.savefig

    def checked(self, fname, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
        dpi = self.dpi
        if isinstance(kwargs.get("dpi"), (int, float)):  # drawn as it is saved
            self.set_dpi(kwargs["dpi"])
        try:
            found[Path(str(fname)).name] = figure_problems(self)
        finally:
            self.set_dpi(dpi)
        return savefig(self, fname, *args, **kwargs)

    with mock.patch.object(Figure, "savefig", checked):
        yield found
