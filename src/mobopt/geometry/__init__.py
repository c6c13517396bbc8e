r"""Geometry of curvature-constrained paths: arcs, common tangents, obstacles, tangent graphs.

The lowest layer of mobopt (numpy/scipy only). It serves the viable-path problems (a Dubins car
of minimum turning radius :math:`R` riding a visiting circle around each sensor, joining circles
by common tangents) and minimum-threat navigation (shortest curvature-constrained path past
disks).

Conventions: angles in radians; direction :math:`s = +1` counter-clockwise (left turn),
:math:`-1` clockwise (right turn); a heading is the angle of the velocity; tolerances are explicit
and relative to the configuration's scale (:data:`EPS`).

Modules
-------
primitives
    :func:`wrap_angle`, :class:`Pose`, :func:`heading_on_circle`, :func:`angle_of`.
arcs
    :func:`arc_sweep`, :func:`arc_length`, :class:`Arc`, :func:`reading_arc_length`.
segments
    :class:`Line`.
polygons
    :class:`RoundedPolygon` (a convex polygon grown by a safety distance).
tangents
    :class:`Tangent`, :func:`circle_tangent`, :func:`tangent_matrix`, polygon tangents.
intersect
    Exact distances and "enters the open region" tests.
paths
    Path length, heading gaps, smoothness, JSON.
tangent_graph
    :func:`build_tangent_graph`, :func:`shortest_path` (Dijkstra).
"""

from mobopt.geometry.arcs import Arc, arc_length, arc_sweep, reading_arc_length
from mobopt.geometry.intersect import (
    arc_hits_disk,
    arc_hits_polygon,
    arc_segment_distance,
    point_arc_distance,
    point_segment_distance,
    segment_hits_disk,
    segment_hits_polygon,
    segment_segment_distance,
)
from mobopt.geometry.paths import (
    Piece,
    heading_gaps,
    is_smooth,
    path_from_json,
    path_length,
    path_to_json,
    piece_from_json,
    piece_to_json,
)
from mobopt.geometry.polygons import RoundedPolygon
from mobopt.geometry.primitives import (
    EPS,
    TWO_PI,
    Pose,
    angle_diff,
    angle_of,
    heading_on_circle,
    length_tol,
    point_on_circle,
    wrap_angle,
)
from mobopt.geometry.segments import Line
from mobopt.geometry.tangent_graph import TangentGraph, build_tangent_graph, shortest_path
from mobopt.geometry.tangents import (
    DIRECTION_PAIRS,
    Tangent,
    TangentMatrix,
    all_circle_tangents,
    circle_point_tangent,
    circle_polygon_tangents,
    circle_tangent,
    point_circle_tangent,
    point_point_tangent,
    polygon_circle_tangents,
    polygon_polygon_tangents,
    pose_circles,
    supports_polygon,
    tangent_matrix,
)

__all__ = [
    "EPS",
    "TWO_PI",
    "Pose",
    "angle_diff",
    "angle_of",
    "heading_on_circle",
    "length_tol",
    "point_on_circle",
    "wrap_angle",
    "Arc",
    "arc_length",
    "arc_sweep",
    "reading_arc_length",
    "Line",
    "RoundedPolygon",
    "DIRECTION_PAIRS",
    "Tangent",
    "TangentMatrix",
    "all_circle_tangents",
    "circle_point_tangent",
    "circle_polygon_tangents",
    "circle_tangent",
    "point_circle_tangent",
    "point_point_tangent",
    "polygon_circle_tangents",
    "polygon_polygon_tangents",
    "pose_circles",
    "supports_polygon",
    "tangent_matrix",
    "arc_hits_disk",
    "arc_hits_polygon",
    "arc_segment_distance",
    "point_arc_distance",
    "point_segment_distance",
    "segment_hits_disk",
    "segment_hits_polygon",
    "segment_segment_distance",
    "Piece",
    "heading_gaps",
    "is_smooth",
    "path_from_json",
    "path_length",
    "path_to_json",
    "piece_from_json",
    "piece_to_json",
    "TangentGraph",
    "build_tangent_graph",
    "shortest_path",
]
