"""Stereo model-based tracking of the robot's own hand (paper II-C), RAPiD-style.

`track_hand(world)` renders the stereo pair and returns a `HandTrack`: the hand pose in the
left stereo camera and in the world (through the believed extrinsics) and `T_fk_to_seen`, the
correction from where forward kinematics puts the hand to where the cameras see it — or a
clear ``not_visible`` / ``not_converged`` status and no pose. The pieces are public for tests,
benchmarks and training: the hand's primitives (`hand_geometry`), its edge model
(`edge_model`), image gradients and normal search, left/right consistency
(`consistent_pairs`), the depth camera's hand points (`hand_sdf`), the robust pose step
(`irls_step`) and the convergence classifier.
"""

from ._classifier import (
    CLASSIFIER_FILE,
    FEATURES,
    ConvergenceClassifier,
    classifier_from_json,
    classifier_path,
    fit_logistic,
    load_classifier,
)
from ._depth import DepthPoints, DepthView, hand_sdf
from ._edges import CREASE, SILHOUETTE, EdgeModel, edge_model
from ._errors import HandTrackingError
from ._frame import (
    STEREO_LEFT,
    STEREO_RIGHT,
    StereoFrame,
    believed_configuration,
    capture_frame,
    tool_site,
)
from ._image import Gradients, Pinhole, edge_normals, image_gradients, project, search_normals
from ._model import HandGeometry, Primitive, hand_bodies, hand_geometry, hand_geoms
from ._overlay import hand_outlines, overlay_payload
from ._pose import apply_steps, irls_step, irls_steps, pose_rows, tukey_weights
from ._skill import last_hand_overlay, track_hand, tracker_for
from ._staging import (
    WORKSPACE_HI_M,
    WORKSPACE_LO_M,
    pose_error_mm_deg,
    present_hand,
    sample_hand_pose,
    true_hand_in_camera,
)
from ._stereo import consistent_pairs
from ._tracker import (
    NOT_CONVERGED,
    NOT_VISIBLE,
    TRACKED,
    EdgeMatches,
    HandTrack,
    HandTracker,
    SeedRun,
    TrackerConfig,
)
from ._training import labelled_runs, perturbed_seeds, train_classifier

__all__ = [
    "CLASSIFIER_FILE",
    "CREASE",
    "FEATURES",
    "NOT_CONVERGED",
    "NOT_VISIBLE",
    "SILHOUETTE",
    "STEREO_LEFT",
    "STEREO_RIGHT",
    "TRACKED",
    "WORKSPACE_HI_M",
    "WORKSPACE_LO_M",
    "ConvergenceClassifier",
    "DepthPoints",
    "DepthView",
    "EdgeMatches",
    "EdgeModel",
    "Gradients",
    "HandGeometry",
    "HandTrack",
    "HandTracker",
    "HandTrackingError",
    "Pinhole",
    "Primitive",
    "SeedRun",
    "StereoFrame",
    "TrackerConfig",
    "apply_steps",
    "believed_configuration",
    "capture_frame",
    "classifier_from_json",
    "classifier_path",
    "consistent_pairs",
    "edge_model",
    "edge_normals",
    "fit_logistic",
    "hand_bodies",
    "hand_geometry",
    "hand_geoms",
    "hand_outlines",
    "hand_sdf",
    "image_gradients",
    "irls_step",
    "irls_steps",
    "labelled_runs",
    "last_hand_overlay",
    "load_classifier",
    "overlay_payload",
    "perturbed_seeds",
    "pose_error_mm_deg",
    "pose_rows",
    "present_hand",
    "project",
    "sample_hand_pose",
    "search_normals",
    "tool_site",
    "track_hand",
    "tracker_for",
    "train_classifier",
    "true_hand_in_camera",
    "tukey_weights",
]
