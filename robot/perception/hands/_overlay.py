"""Console overlay: the tracked and the FK hand outlines as 2-D polylines in each stereo image.

The payload a `hand_track` event would carry (WS `/api/events`, `{type: "hand_track", t, data}`),
JSON-able, poses as row-major 4×4 lists (metres), pixels with x right and y down::

    {"t": sim time [s], "status": "tracked" | "not_visible" | "not_converged",
     "camera": "stereo_left", "probability": p(converged), "n_points": int,
     "n_consistent": int, "compute_s": tracking time,
     "T_cam_hand" | "T_world_hand" | "T_fk_to_seen": 4×4 or null unless tracked,
     "T_world_hand_fk": 4×4,
     "images": {camera: {"width", "height"}},
     "outlines": {camera: {"fk": [[[u, v], ...], ...], "tracked": [...]}}}

The console draws "fk" (where forward kinematics puts the hand) and "tracked" (where the
cameras see it) over the matching camera image; one polyline per visible hand edge.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..._spatial import FloatArray
from ._edges import EdgeModel
from ._frame import StereoFrame
from ._image import F_MJ_OPT, project
from ._tracker import HandTrack


def _polylines(model: EdgeModel, frame: StereoFrame, cam: str, T_world_hand: FloatArray) -> list:
    T_wc = frame.T_world_cam[cam]
    P_w = model.points_m @ T_world_hand[:3, :3].T + T_world_hand[:3, 3]
    X = (P_w - T_wc[:3, 3]) @ T_wc[:3, :3] @ F_MJ_OPT[:3, :3]
    uv, _, front = project(frame.intrinsics[cam], X)
    lines = []
    for e in np.unique(model.edge_id):
        sel = (model.edge_id == e) & front
        if np.count_nonzero(sel) >= 2:
            lines.append(np.round(uv[sel], 2).tolist())
    return lines


def hand_outlines(track: HandTrack, frame: StereoFrame) -> dict[str, dict[str, list]]:
    """Per camera, {"fk": polylines, "tracked": polylines}: each polyline a list of [u, v]
    pixels (image x right, y down) along one visible hand edge. "tracked" is empty unless the
    hand was tracked; both are empty when no edge model was built (not visible)."""
    out: dict[str, dict[str, list]] = {}
    for cam in frame.cameras:
        fk: list = []
        tracked: list = []
        if track.model is not None:
            fk = _polylines(track.model, frame, cam, track.T_world_hand_fk)
            if track.T_world_hand is not None:
                tracked = _polylines(track.model, frame, cam, track.T_world_hand)
        out[cam] = {"fk": fk, "tracked": tracked}
    return out


def overlay_payload(track: HandTrack, frame: StereoFrame) -> dict[str, Any]:
    """The JSON-able `hand_track` event data the console draws over the stereo images."""

    def mat(T: FloatArray | None) -> list | None:
        return None if T is None else np.asarray(T).tolist()

    return {
        "t": frame.t_s,
        "status": track.status,
        "camera": track.camera,
        "probability": track.probability,
        "n_points": track.n_points,
        "n_consistent": track.n_consistent,
        "compute_s": track.compute_s,
        "T_cam_hand": mat(track.T_cam_hand),
        "T_world_hand": mat(track.T_world_hand),
        "T_world_hand_fk": mat(track.T_world_hand_fk),
        "T_fk_to_seen": mat(track.T_fk_to_seen),
        "images": {
            c: {"width": frame.intrinsics[c].width, "height": frame.intrinsics[c].height}
            for c in frame.cameras
        },
        "outlines": hand_outlines(track, frame),
    }
