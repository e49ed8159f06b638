"""From 3D points to map elements: group points by instance, turn each group
into polylines (ordered open curves, or a closed polygon for crossings),
clip them to the perception range and resample them.

Shared by every label generator that produces point clouds (IPM weak
labels, NeRF pseudo labels).

Open classes: a divider instance is one curve, the longest path of its
points' minimum spanning tree (:func:`order_open`). A boundary instance
(one ring id) may form several curves, as a ring does where it leaves the
range and comes back, or where both edges of a road run through the range:
its tree is cut at edges longer than ``max_gap`` and at jumps across the
road (an edge of at least ``min_jump`` at more than ``max_turn`` degrees to
the line it leaves), and each part gives its longest path
(:func:`split_curves`; a curve around a corner stays one). Dividers are not
split: a line cut in two costs more AP than the rare joined pair
(measured, docs/benchmarks.md).

Closed classes (crossings): the convex hull of the points, simplified to
the fewest corners (at least four) that change its area by little
(:func:`fit_polygon`): a skewed quadrilateral spanning a road
stays one, a rectangle stays a rectangle, and pixels missing inside
(occluded or unlabelled) do not change the outline. Rings are closed and
clockwise, as the GT's are; the range clips them into open pieces where
they cross its edge, as it clips the GT.
"""
from typing import Iterator, List, Sequence

import cv2
import numpy as np
from scipy.sparse.csgraph import (connected_components, minimum_spanning_tree,
                                  shortest_path)
from scipy.spatial.distance import cdist

from ..structures import (MAP_CLASSES, MapElements, clip_polyline,
                          resample_polylines)

__all__ = [
    'voxel_centres', 'order_open', 'split_curves', 'fit_rectangle',
    'fit_polygon', 'fit_instances'
]


def voxel_centres(points: np.ndarray, voxel: float) -> np.ndarray:
    """Mean point of every occupied XY cell.

    Args:
        points (ndarray): (M, D) points, metres.
        voxel (float): XY cell size, metres.

    Returns:
        ndarray: (K, D) cell means.
    """
    cells = np.floor(points[:, :2] / voxel).astype(np.int64)
    _, inverse, counts = np.unique(cells, axis=0, return_inverse=True,
                                   return_counts=True)
    sums = np.zeros((len(counts), points.shape[1]))
    np.add.at(sums, inverse.ravel(), points)
    return sums / counts[:, None]


def _tree(nodes):
    """The symmetric minimum spanning tree of points (XY distances)."""
    tree = minimum_spanning_tree(cdist(nodes[:, :2], nodes[:, :2]))
    return tree + tree.T


def order_open(nodes: np.ndarray) -> np.ndarray:
    """Orders points along an open curve: the longest path (in XY) of their
    minimum spanning tree; side branches are dropped.

    Args:
        nodes (ndarray): (K, D) points, K >= 2.

    Returns:
        ndarray: (V, D) the points of the path, in order.
    """
    tree = _tree(nodes)
    far = shortest_path(tree, indices=0, directed=False)
    start = int(np.argmax(np.where(np.isfinite(far), far, -1)))
    dist, pred = shortest_path(tree, indices=start, directed=False,
                               return_predecessors=True)
    end = int(np.argmax(np.where(np.isfinite(dist), dist, -1)))
    path = [end]
    while path[-1] != start:
        path.append(pred[path[-1]])
    return nodes[path[::-1]]


def _length(line):
    return float(np.linalg.norm(np.diff(line[:, :2], axis=0), axis=1).sum())


def _tangents(nodes, centres, radius):
    """Principal XY direction of the nodes within ``radius`` of each centre,
    (E, 2) unit vectors, and whether that neighbourhood is line-like, (E,)
    (its spread along the direction at least 3 times that across)."""
    near = (cdist(nodes[centres, :2], nodes[:, :2]) <= radius).astype(float)
    count = near.sum(1, keepdims=True)
    mean = near @ nodes[:, :2] / count
    x = nodes[:, 0][None] - mean[:, :1]
    y = nodes[:, 1][None] - mean[:, 1:]
    sxx, syy, sxy = ((near * v).sum(1) for v in (x * x, y * y, x * y))
    angle = 0.5 * np.arctan2(2 * sxy, sxx - syy)
    direction = np.stack([np.cos(angle), np.sin(angle)], 1)
    spread = np.sqrt((sxx - syy)**2 + 4 * sxy**2)
    along, across = (sxx + syy + spread) / 2, (sxx + syy - spread) / 2
    return direction, along >= 9 * np.maximum(across, 1e-12)


def _parts(nodes, max_gap, min_jump, max_turn, radius):
    """The groups of points that stay together when the spanning tree is
    cut at edges longer than ``max_gap``, and at edges longer than
    ``min_jump`` that leave a line-like neighbourhood at more than
    ``max_turn`` degrees from its direction (a jump across the road, not a
    gap along the line)."""
    if len(nodes) < 2:
        return [nodes]
    tree = minimum_spanning_tree(cdist(nodes[:, :2], nodes[:, :2])).tocoo()
    keep = tree.data <= max_gap
    jump = np.flatnonzero(keep & (tree.data > min_jump))
    if len(jump):
        ends = np.concatenate([tree.row[jump], tree.col[jump]])
        direction, line_like = _tangents(nodes, ends, radius)
        edge = nodes[tree.col[jump], :2] - nodes[tree.row[jump], :2]
        edge /= np.linalg.norm(edge, axis=1, keepdims=True)
        cos = np.abs((np.concatenate([edge, edge]) * direction).sum(1))
        turns = line_like & (cos < np.cos(np.radians(max_turn)))
        keep[jump[turns[:len(jump)] | turns[len(jump):]]] = False
    tree.data, tree.row, tree.col = (tree.data[keep], tree.row[keep],
                                     tree.col[keep])
    count, which = connected_components(tree, directed=False)
    return [nodes[which == k] for k in range(count)]


def split_curves(nodes: np.ndarray, max_gap: float = 10.0,
                 min_length: float = 1.0, min_jump: float = 5.0,
                 max_turn: float = 45.0,
                 radius: float = 3.0) -> Iterator[np.ndarray]:
    """The open curves a set of points forms: the points are split where
    their spanning tree has an edge longer than ``max_gap``, or longer than
    ``min_jump`` and at more than ``max_turn`` degrees to the direction of
    the points within ``radius`` of either of its ends (where those points
    lie along a line); each part gives the longest path of its tree
    (:func:`order_open`).

    Args:
        nodes (ndarray): (K, D) points (one per voxel), metres.
        max_gap (float): points farther apart (XY) than this along their
            spanning tree belong to different curves, metres.
        min_length (float): shorter curves (XY) are dropped, metres.
        min_jump (float): shorter edges are never cut by direction, metres.
        max_turn (float): the largest angle between an edge and the line
            it leaves, degrees.
        radius (float): the neighbourhood giving a line's direction,
            metres.

    Yields:
        ndarray: (V, D) ordered curves.
    """
    for part in _parts(nodes, max_gap, min_jump, max_turn, radius):
        if len(part) >= 2:
            curve = order_open(part)
            if _length(curve) >= min_length:
                yield curve


def _plane_heights(points, xy):
    """Heights at ``xy`` of the least-squares plane through ``points``."""
    design = np.column_stack([np.ones(len(points)), points[:, :2]])
    coef = np.linalg.lstsq(design, points[:, 2], rcond=None)[0]
    return coef[0] + xy @ coef[1:]


def _closed_ring(corners, points):
    """A closed clockwise ring through XY corners, heights from a plane
    through the points."""
    x, y = corners[:, 0], corners[:, 1]
    if x @ np.roll(y, -1) - y @ np.roll(x, -1) > 0:
        corners = corners[::-1]
    ring = np.column_stack([corners, _plane_heights(points, corners)])
    return np.concatenate([ring, ring[:1]])


def fit_rectangle(points: np.ndarray) -> np.ndarray:
    """The minimum-area rectangle around points (XY) as a closed clockwise
    ring, heights from a least-squares plane through the points.

    Args:
        points (ndarray): (K, 3) points, K >= 3, metres.

    Returns:
        ndarray: (5, 3) the closed ring.
    """
    xy = points[:, :2].astype(np.float32)
    corners = cv2.boxPoints(cv2.minAreaRect(xy)).astype(np.float64)
    centre = corners.mean(axis=0)
    corners = corners[np.argsort(np.arctan2(corners[:, 1] - centre[1],
                                            corners[:, 0] - centre[0]))]
    return _closed_ring(corners, points)


def _triangle_areas(polygon):
    """(H,) area of the triangle each vertex makes with its neighbours."""
    prev, nxt = np.roll(polygon, 1, axis=0), np.roll(polygon, -1, axis=0)
    a, b = prev - polygon, nxt - polygon
    return 0.5 * np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])


def _edge_extensions(polygon):
    """For each edge i (vertex i to i + 1): the point where its neighbouring
    edges, extended, meet, (H, 2), and the area that replacing the edge by
    that point adds, (H,) (inf where they do not meet beyond the edge)."""
    prev, a = np.roll(polygon, 1, axis=0), polygon
    b, nxt = np.roll(polygon, -1, axis=0), np.roll(polygon, -2, axis=0)
    u, v = a - prev, b - nxt  # along the neighbours, towards the edge
    w = nxt - prev
    denom = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    with np.errstate(divide='ignore', invalid='ignore'):
        s = (w[:, 0] * v[:, 1] - w[:, 1] * v[:, 0]) / denom
        t = (w[:, 0] * u[:, 1] - w[:, 1] * u[:, 0]) / denom
    meet = prev + s[:, None] * u
    ab, am = b - a, meet - a
    added = 0.5 * np.abs(ab[:, 0] * am[:, 1] - ab[:, 1] * am[:, 0])
    ok = np.isfinite(s) & (s >= 1) & (t >= 1)
    return meet, np.where(ok, added, np.inf)


def fit_polygon(points: np.ndarray, max_area_change: float = 0.01,
                min_corners: int = 4) -> np.ndarray:
    """The outline of points as a simplified convex polygon: their convex
    hull (XY), simplified step by step by the cheaper of cutting a corner
    (the area of the triangle it makes with its neighbours is lost) and
    replacing an edge by the point where its neighbouring edges meet (the
    area of that triangle is added; it restores a corner the points did not
    quite reach), while a step changes at most ``max_area_change`` of the
    hull's area and more than ``min_corners`` remain. Heights come from a
    least-squares plane through the points.

    Args:
        points (ndarray): (K, 3) points, K >= 3, metres.
        max_area_change (float): the largest share of the hull's area one
            step may change.
        min_corners (int): corners kept at least (4: a quadrilateral).

    Returns:
        ndarray: (C + 1, 3) the closed clockwise ring, C corners.
    """
    hull = cv2.convexHull(points[:, :2].astype(np.float32))
    polygon = hull[:, 0].astype(np.float64)
    if len(polygon) < 3:
        return fit_rectangle(points)
    x, y = polygon[:, 0], polygon[:, 1]
    area = 0.5 * abs(x @ np.roll(y, -1) - y @ np.roll(x, -1))
    while len(polygon) > min_corners:
        cut = _triangle_areas(polygon)
        meet, added = _edge_extensions(polygon)
        i, j = int(np.argmin(cut)), int(np.argmin(added))
        if min(cut[i], added[j]) > max_area_change * area:
            break
        if cut[i] <= added[j]:
            polygon = np.delete(polygon, i, axis=0)
        else:
            polygon[j] = meet[j]
            polygon = np.delete(polygon, (j + 1) % len(polygon), axis=0)
    return _closed_ring(polygon, points)


def _smooth(line, passes=2):
    """Moving average over 3 points of an open line; its ends are kept."""
    out = line.copy()
    for _ in range(passes if len(out) > 2 else 0):
        out[1:-1] = (out[:-2] + out[1:-1] + out[2:]) / 3
    return out


def fit_instances(points: np.ndarray, instance: np.ndarray,
                  label: np.ndarray, pc_range: Sequence[float],
                  num_points: int = 20, voxel: float = 0.5,
                  min_points: int = 3, min_length: float = 1.0,
                  closed_classes: Sequence[int] = (
                      MAP_CLASSES.index('ped_crossing'), ),
                  split_classes: Sequence[int] = (
                      MAP_CLASSES.index('boundary'), ),
                  margin: float = 3.0, max_gap: float = 10.0,
                  min_jump: float = 5.0, max_turn: float = 45.0,
                  max_area_change: float = 0.01) -> MapElements:
    """Map elements of one frame from labelled 3D points.

    Points are kept within ``margin`` of the perception range and grouped
    by instance; each group gets its most frequent class, is thinned to one
    point per ``voxel`` cell and becomes a closed polygon
    (``closed_classes``, :func:`fit_polygon`) or open curves
    (:func:`split_curves`, smoothed); the result is clipped to the
    perception range and resampled to ``num_points`` points per piece.
    Instances never merge: lines within a metre of each other (a median's
    dividers and boundary) keep their own elements.

    Args:
        points (ndarray): (M, 3) points, ego frame, metres.
        instance (ndarray): (M,) instance id of each point.
        label (ndarray): (M,) class id of each point.
        pc_range (Sequence[float]): x_min, y_min, z_min, x_max, y_max,
            z_max, metres.
        num_points (int): P, points per element.
        voxel (float): thinning cell, metres.
        min_points (int): fewer cells than this make no element.
        min_length (float): pieces shorter (XY) are dropped, metres.
        closed_classes (Sequence[int]): classes fitted as closed rings.
        split_classes (Sequence[int]): open classes whose instances may
            form several curves (:func:`split_curves`; boundaries: one ring
            id covers every visible piece of its ring); an instance of
            another open class is one curve (dividers).
        margin (float): points farther outside the range are ignored
            (distant IPM points are the least accurate), metres.
        max_gap (float): see :func:`split_curves`.
        min_jump (float): see :func:`split_curves`.
        max_turn (float): see :func:`split_curves`.
        max_area_change (float): see :func:`fit_polygon`.

    Returns:
        MapElements: (N, P, 3), no scores; ``instances``: the instance id
        each element was fitted from.
    """
    box = (pc_range[0], pc_range[1], pc_range[3], pc_range[4])
    lo = np.array(box[:2]) - margin
    hi = np.array(box[2:]) + margin
    near = ((points[:, :2] >= lo) & (points[:, :2] <= hi)).all(axis=1)
    points, instance, label = points[near], instance[near], label[near]
    labels, lines, owners = [], [], []
    for inst in np.unique(instance):
        mask = instance == inst
        cls = int(np.bincount(label[mask]).argmax())
        nodes = voxel_centres(points[mask], voxel)
        closed = cls in closed_classes
        if len(nodes) < max(min_points, 3 if closed else 2):
            continue
        if closed:
            curves: List[np.ndarray] = [fit_polygon(nodes, max_area_change)]
        elif cls in split_classes:
            curves = [_smooth(c) for c in split_curves(
                nodes, max_gap, min_length, min_jump, max_turn)]
        else:
            curves = [_smooth(order_open(nodes))]
        for curve in curves:
            for piece in clip_polyline(curve, box, min_length):
                labels.append(cls)
                lines.append(piece)
                owners.append(inst)
    if not lines:
        return MapElements.empty(num_points, 3, with_instances=True)
    return MapElements(labels, resample_polylines(lines, num_points),
                       instances=owners)
