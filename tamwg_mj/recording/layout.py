"""The recording's blueprint: how the viewer lays out the views when the file opens."""

from __future__ import annotations

import rerun.blueprint as rrb

from tamwg_mj.recording import paths as P

# Left to right as the rat sees: its left camera, front, right.
CAMERA_ORDER = ("cam_left", "cam_front", "cam_right")


def blueprint(cameras: tuple[str, ...] = CAMERA_ORDER) -> rrb.Blueprint:
    """Cameras on top (when any), maze and world graph below; model activity on the right."""
    spatial = rrb.Horizontal(
        rrb.Spatial2DView(origin=P.MAZE, name="maze (true pose, top-down)"),
        rrb.GraphView(origin=P.GRAPH, name="WorldGraphL"),
    )
    left: rrb.Container
    if cameras:
        cams = rrb.Horizontal(*(rrb.Spatial2DView(origin=f"{P.CAMERA}/{c}", name=c)
                                for c in cameras))
        left = rrb.Vertical(cams, spatial, row_shares=[1, 2])
    else:
        left = rrb.Vertical(spatial)
    bars = rrb.Grid(*(rrb.BarChartView(origin=f"{P.SCHEMAS}/{k}", name=k) for k in P.BAR_KEYS),
                    grid_columns=2)
    right = rrb.Vertical(
        bars,
        rrb.TimeSeriesView(origin=P.SIGNALS, name="drive, reward, reinforcement, TD errors"),
        rrb.TimeSeriesView(origin=P.EXPECTATIONS, name="WG expectations by direction"),
        rrb.TextLogView(origin=P.EVENTS, name="phases and trials"),
        row_shares=[3, 2, 2, 2],
    )
    return rrb.Blueprint(rrb.Horizontal(left, right, column_shares=[3, 2]),
                         rrb.TimePanel(state="expanded"), collapse_panels=False)
