"""From 3D points to map elements: group points by instance, turn each group
into a polyline (an ordered open curve, or a rectangle ring for crossings),
clip it to the perception range and resample it.

Shared by every label generator that produces point clouds (IPM weak
labels, NeRF pseudo labels).
"""
from typing import Sequence

import cv2
import numpy as np
from scipy.sparse.csgraph import minimum_spanning_tree, shortest_path
from scipy.spatial.distance import cdist

from ..structures import (MAP_CLASSES, MapElements, clip_polyline,
                          resample_polylines)

__all__ = ['voxel_centres', 'order_open', 'fit_rectangle', 'fit_instances']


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


def order_open(nodes: np.ndarray) -> np.ndarray:
    """Orders points along an open curve: the longest path (in XY) of their
    minimum spanning tree; side branches are dropped.

    Args:
        nodes (ndarray): (K, D) points, K >= 2.

    Returns:
        ndarray: (V, D) the points of the path, in order.
    """
    tree = minimum_spanning_tree(cdist(nodes[:, :2], nodes[:, :2]))
    tree = tree + tree.T
    far = shortest_path(tree, indices=0, directed=False)
    start = int(np.argmax(np.where(np.isfinite(far), far, -1)))
    dist, pred = shortest_path(tree, indices=start, directed=False,
                               return_predecessors=True)
    end = int(np.argmax(np.where(np.isfinite(dist), dist, -1)))
    path = [end]
    while path[-1] != start:
        path.append(pred[path[-1]])
    return nodes[path[::-1]]


def fit_rectangle(points: np.ndarray) -> np.ndarray:
    """The minimum-area rectangle around points (XY) as a closed ring,
    heights from a least-squares plane through the points: suited to
    crossings, whose outlines are (near) rectangles.

    Args:
        points (ndarray): (K, 3) points, K >= 3, metres.

    Returns:
        ndarray: (5, 3) the closed ring, counter-clockwise.
    """
    xy = points[:, :2].astype(np.float32)
    corners = cv2.boxPoints(cv2.minAreaRect(xy)).astype(np.float64)
    centre = corners.mean(axis=0)
    corners = corners[np.argsort(np.arctan2(corners[:, 1] - centre[1],
                                            corners[:, 0] - centre[0]))]
    design = np.column_stack([np.ones(len(points)), points[:, :2]])
    coef = np.linalg.lstsq(design, points[:, 2], rcond=None)[0]
    z = coef[0] + corners @ coef[1:]
    ring = np.column_stack([corners, z])
    return np.concatenate([ring, ring[:1]])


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
                  margin: float = 3.0) -> MapElements:
    """Map elements of one frame from labelled 3D points.

    Points are kept within ``margin`` of the perception range and grouped
    by instance; each group gets its most frequent class, is thinned to one
    point per ``voxel`` cell and becomes a rectangle (``closed_classes``,
    :func:`fit_rectangle`) or an open curve (:func:`order_open`, smoothed);
    the result is clipped to the perception range and resampled to
    ``num_points`` points per piece.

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
        margin (float): points farther outside the range are ignored
            (distant IPM points are the least accurate), metres.

    Returns:
        MapElements: (N, P, 3), no scores.
    """
    box = (pc_range[0], pc_range[1], pc_range[3], pc_range[4])
    lo = np.array(box[:2]) - margin
    hi = np.array(box[2:]) + margin
    near = ((points[:, :2] >= lo) & (points[:, :2] <= hi)).all(axis=1)
    points, instance, label = points[near], instance[near], label[near]
    labels, lines = [], []
    for inst in np.unique(instance):
        mask = instance == inst
        cls = int(np.bincount(label[mask]).argmax())
        nodes = voxel_centres(points[mask], voxel)
        closed = cls in closed_classes
        if len(nodes) < max(min_points, 3 if closed else 2):
            continue
        line = (fit_rectangle(nodes) if closed else
                _smooth(order_open(nodes)))
        for piece in clip_polyline(line, box, min_length):
            labels.append(cls)
            lines.append(piece)
    if not lines:
        return MapElements.empty(num_points, 3)
    return MapElements(labels, resample_polylines(lines, num_points))
