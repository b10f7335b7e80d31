"""The Foxglove layout shipped as ``serve/static/foxglove_layout.json``, built with ``foxglove.layouts``.

A 3D panel (top-down over the ``map`` frame: the map and score map grids, the four scans,
the tracks, the robot and seats, the plan, goal and waiting position) beside the target's
state (a state-transitions strip of ``/target/state.state`` and ``.action``, the raw
``/target/state`` message, and the latest control event of ``/events``). :func:`layout_json` makes the file; a test checks the shipped
file is what it makes, so the layout follows the channels of :mod:`attendant.serve.foxglove_live`.
"""

from __future__ import annotations

import json

import foxglove.layouts as fl

SCAN_COLOURS = {"front_shin": "#e53935", "rear_shin": "#fb8c00", "front_waist": "#1e88e5", "rear_waist": "#8e24aa"}
"""The colour of each scanner's points."""


def foxglove_layout() -> fl.Layout:
    """The layout (see the module docstring)."""
    topics: dict[str, fl.BaseRendererTopicSettings] = {
        "/map": fl.BaseRendererGridTopicSettings(
            visible=True, color_mode="gradient", color_field="occupancy", gradient=("#ffffffff", "#202020ff")
        ),
        "/score_map": fl.BaseRendererGridTopicSettings(
            visible=True, color_mode="colormap", color_field="score", color_map="turbo", explicit_alpha=0.6
        ),
        **{
            f"/scan/{name}": fl.BaseRendererLaserScanTopicSettings(
                visible=True, point_size=3.0, color_mode="flat", flat_color=colour
            )
            for name, colour in SCAN_COLOURS.items()
        },
        "/plan": fl.BaseRendererPosesTopicSettings(visible=True, type="line", line_width=0.05),
        "/goal": fl.BaseRendererPoseTopicSettings(visible=True, type="arrow", color="#43a047"),
        "/waiting_position": fl.BaseRendererPoseTopicSettings(visible=True, type="arrow", color="#ffb300"),
    }
    scene = fl.ThreeDeePanel(
        title="attendant",
        config=fl.ThreeDeeConfig(
            follow_tf="map",
            fixed_frame="map",
            follow_mode="follow-none",
            camera_state=fl.ThreeDeeCameraState(
                perspective=False, distance=18.0, phi=0.0, target=(8.0, 2.5, 0.0), theta_offset=0.0
            ),
            topics=topics,
        ),
    )
    states = fl.StateTransitionsPanel(
        config=fl.StateTransitionsConfig(
            paths=[
                fl.StateTransitionsSeries(value="/target/state.state", label="target state"),
                fl.StateTransitionsSeries(value="/target/state.action", label="action"),
            ]
        )
    )
    raw = fl.RawMessagesPanel(config=fl.RawMessagesConfig(topic_path="/target/state", expansion="all"))
    events = fl.RawMessagesPanel(config=fl.RawMessagesConfig(topic_path="/events", expansion="all"))
    side = fl.SplitContainer(
        direction="column",
        items=[
            fl.SplitItem(proportion=1, content=states),
            fl.SplitItem(proportion=2, content=raw),
            fl.SplitItem(proportion=1, content=events),
        ],
    )
    return fl.Layout(
        content=fl.SplitContainer(
            direction="row", items=[fl.SplitItem(proportion=3, content=scene), fl.SplitItem(proportion=1, content=side)]
        )
    )


def layout_json() -> str:
    """The layout file's text: indented JSON with a final newline."""
    return json.dumps(json.loads(foxglove_layout().to_json()), indent=2) + "\n"
