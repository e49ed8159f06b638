"""render: the synthetic world's renderer at the default CPU resolution
(nuScenes-like rig, 6 cameras of 112 x 63, hilly terrain) with 2D labels
at ``--label-scale`` (default the world's, 3: 336 x 189) of every element
within the annotator's 60 m: ``--frames`` frames of one scene, timed for
the rendering alone (ray casting and shading) and for a frame's whole
production (rendering, GT clipping, 2D labels, JPEG and PNG encoding in
memory). Scene building is reported apart.

world: how far the hilly synthetic world's GT leaves the ego ground plane:
over ``--frames`` scenes (4 frames each, no rendering), the largest |z| of
the GT within the perception range per frame and its z span; the ego's
largest grade and roll; beside the ego (|x| < 5 m) the largest |z| of the
boundaries (``boundary_lift``: what the ego's own ground plane misses
there, crowns and cross slopes) and the height gap between the boundaries
on its left and right; the GT elements per frame per class and the share
of frames where a boundary ring is clipped into several pieces.
"""
import time

import numpy as np
import torch


def bench_render(args):
    import cv2

    from projects.maprf.data_preparation.converters import (frame_elements,
                                                            load_rig,
                                                            nearby_elements,
                                                            project_labels,
                                                            scale_rig)
    from projects.maprf.data_preparation.synthetic import (WorldSettings,
                                                           build_scene)
    from projects.maprf.data_preparation.synthetic.renderer import Renderer
    settings = WorldSettings(frames=max(args.frames, 20))
    if args.label_scale is not None:
        settings.label_scale = args.label_scale
    start = time.perf_counter()
    world, poses, _ = build_scene(np.random.default_rng(args.seed),
                                  settings)
    rig = load_rig(settings.rig, settings.image_scale)
    label_rig = scale_rig(rig, settings.label_scale)
    renderer = Renderer(world, rig)
    build = time.perf_counter() - start
    renderer.render(poses[0], 0)  # warm-up
    start = time.perf_counter()
    for f in range(args.frames):
        renderer.render(poses[f % len(poses)], f)
    render = time.perf_counter() - start
    start = time.perf_counter()
    for f in range(args.frames):
        pose = poses[f % len(poses)]
        images, distances = renderer.render(pose, f)
        frame_elements(world.elements, pose, settings.pc_range)  # the GT
        semantic, instance = project_labels(
            nearby_elements(world.elements, pose,
                            settings.annotator_distance), label_rig,
            distances, settings.label_width,
            max_distance=settings.annotator_distance)
        for image, sem, ins in zip(images, semantic, instance):
            cv2.imencode('.jpg', image, [cv2.IMWRITE_JPEG_QUALITY, 92])
            cv2.imencode('.png', sem)
            cv2.imencode('.png', ins.astype(np.uint16))
    full = time.perf_counter() - start
    w, h = rig.sizes[0]
    label_w, label_h = label_rig.sizes[0]
    return dict(
        benchmark='render',
        cameras=len(rig),
        image=f'{w}x{h}',
        labels=f'{label_w}x{label_h}',
        frames=args.frames,
        scene_build_seconds=round(build, 3),
        render_frames_per_second=round(args.frames / render, 1),
        frame_with_labels_frames_per_second=round(args.frames / full, 1),
        threads=torch.get_num_threads())


def bench_world(args):
    from collections import Counter

    from projects.maprf.data_preparation.converters import frame_elements
    from projects.maprf.data_preparation.synthetic import (WorldSettings,
                                                           build_scene)
    from projects.maprf.structures import MAP_CLASSES
    settings = WorldSettings(terrain='hilly')
    departure, span, slope, roll, lift, gap = [], [], [], [], [], []
    counts, split = [], []
    start = time.perf_counter()
    for i in range(args.frames):
        world, poses, _ = build_scene(
            np.random.default_rng([args.seed, 0, i]), settings)
        forward = poses[:, :3, 0]
        slope.append(np.abs(forward[:, 2] / np.linalg.norm(
            forward[:, :2], axis=1)).max())
        roll.append(np.abs(poses[:, 2, 1]).max())
        for f in range(0, len(poses), len(poses) // 4):
            pieces = frame_elements(world.elements, poses[f],
                                    settings.pc_range)
            counts.append(np.bincount([p[1] for p in pieces],
                                      minlength=len(MAP_CLASSES)))
            rings = Counter(p[0] for p in pieces if p[1] == 2)
            split.append(max(rings.values(), default=0) >= 2)
            if pieces:
                z = np.concatenate([p[2][:, 2] for p in pieces])
                departure.append(np.abs(z).max())
                span.append(np.ptp(z))
            edges = [p[2] for p in pieces if p[1] == 2]
            edges = np.concatenate(edges) if edges else np.zeros((0, 3))
            edges = edges[np.abs(edges[:, 0]) < 5]  # beside the ego
            if len(edges):
                lift.append(np.abs(edges[:, 2]).max())
            left, right = edges[edges[:, 1] > 0], edges[edges[:, 1] < 0]
            if len(left) and len(right):
                gap.append(abs(left[:, 2].mean() - right[:, 2].mean()))
    departure, span, lift = np.array(departure), np.array(span), np.array(
        lift)
    counts = np.mean(counts, axis=0)
    return dict(
        benchmark='world',
        scenes=args.frames,
        frames=len(departure),
        departure_median_m=round(float(np.median(departure)), 3),
        departure_p90_m=round(float(np.percentile(departure, 90)), 3),
        departure_max_m=round(float(departure.max()), 3),
        z_span_over_1m_fraction=round(float((span > 1).mean()), 3),
        ego_slope_max=round(float(max(slope)), 3),
        ego_roll_max=round(float(max(roll)), 3),
        boundary_lift_median_m=round(float(np.median(lift)), 3),
        boundary_lift_p90_m=round(float(np.percentile(lift, 90)), 3),
        side_gap_median_m=round(float(np.median(gap)), 3),
        side_gap_max_m=round(float(max(gap)), 3),
        elements_per_frame={c: round(float(n), 2)
                            for c, n in zip(MAP_CLASSES, counts)},
        ring_split_frame_fraction=round(float(np.mean(split)), 3),
        seconds=round(time.perf_counter() - start, 1))
