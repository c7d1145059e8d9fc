"""An object with the best grasp of each style (sec. 7): contacts, normals, friction cones.

    python examples/grasp_styles.py --object bottle               # Meshcat, until Ctrl-C
    python examples/grasp_styles.py --object box --duration 10
    python examples/grasp_styles.py --object bottle --png grasps.png --test   # PNG, exit

The Meshcat view puts the three styles side by side (style 1 left, 3 right); the PNG
shows the same with matplotlib. Runs headless: Meshcat serves on localhost.
"""

import sys

import numpy as np

from drake_grasp.grasping import plan_grasps
from drake_grasp.grasping.quality import tangent_frames
from drake_grasp.objects import make_object
from serving import frame_cube, object_diagram_arguments, serve

COLORS = {1: (0.85, 0.1, 0.1), 2: (0.1, 0.6, 0.1), 3: (0.1, 0.3, 0.9)}
FINGER_LABELS = ("F1", "F2", "F3")


def cone_lines(point, normal, friction, length):
    """Segments (k, 2, 3) drawing the friction cone of a contact (pointing into the object)."""
    tangents = tangent_frames(normal[None])[0]
    phi = np.linspace(0, 2 * np.pi, 9)[:-1]
    directions = -normal + friction * (np.cos(phi)[:, None] * tangents[0]
                                       + np.sin(phi)[:, None] * tangents[1])
    directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
    ends = point - length * directions      # the cone opens outward, towards the finger
    return np.stack([np.broadcast_to(point, ends.shape), ends], axis=1)


def draw_meshcat(meshcat, obj, plan, friction, spacing):
    from pydrake.geometry import Rgba, Sphere, TriangleSurfaceMesh, SurfaceTriangle
    from pydrake.math import RigidTransform

    vertices, triangles = obj.mesh(48)
    mesh = TriangleSurfaceMesh([SurfaceTriangle(*t) for t in triangles.tolist()], vertices)
    for column, style in enumerate((1, 2, 3)):
        offset = np.array([(column - 1) * spacing, 0.0, 0.0])
        path = f"grasps/style_{style}"
        meshcat.SetObject(f"{path}/object", mesh, Rgba(0.95, 0.45, 0.05, 0.5))
        meshcat.SetTransform(path, RigidTransform(offset))
        grasp = plan.best(style)
        if grasp is None:
            continue
        r, g, b = COLORS[style]
        contacts = [(grasp.contacts, grasp.normals)]
        if grasp.palm is not None:
            contacts.append((grasp.palm.points, grasp.palm.normals))
        for group, (points, normals) in enumerate(contacts):
            for k, (p, n) in enumerate(zip(points, normals)):
                name = f"{path}/contact_{group}_{k}"
                meshcat.SetObject(f"{name}/point", Sphere(0.003), Rgba(r, g, b, 1))
                meshcat.SetTransform(f"{name}/point", RigidTransform(p))
                meshcat.SetLine(f"{name}/normal", np.stack([p, p + 0.03 * n], axis=1), 2.0,
                                Rgba(0, 0, 0, 1))
                for i, segment in enumerate(cone_lines(p, n, friction, 0.025)):
                    meshcat.SetLine(f"{name}/cone_{i}", segment.T, 1.0, Rgba(r, g, b, 0.8))


def draw_png(path, obj, plan, friction):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    vertices, triangles = obj.mesh(32)
    figure = plt.figure(figsize=(13, 4.6))
    for column, style in enumerate((1, 2, 3)):
        axes = figure.add_subplot(1, 3, column + 1, projection="3d")
        axes.plot_trisurf(*vertices.T, triangles=triangles, color=(0.95, 0.55, 0.2),
                          alpha=0.25, linewidth=0)
        grasp = plan.best(style)
        title = f"style {style}"
        if grasp is None:
            title += ": none\n" + plan.reasons.get(style, "")[:48]
        else:
            title += f": epsilon (Ferrari-Canny) {grasp.quality.epsilon:.3f}"
            groups = [(grasp.contacts, grasp.normals, FINGER_LABELS)]
            if grasp.palm is not None:
                groups.append((grasp.palm.points, grasp.palm.normals, ("palm",) * 3))
            for points, normals, labels in groups:
                for p, n, label in zip(points, normals, labels):
                    axes.scatter(*p, color=COLORS[style], s=25)
                    axes.quiver(*p, *(0.03 * n), color="k", linewidth=1)
                    for segment in cone_lines(p, n, friction, 0.02):
                        axes.plot(*segment.T, color=COLORS[style], linewidth=0.6)
                    if label != "palm" or p is points[0]:
                        axes.text(*(p + 0.035 * n), label, fontsize=8)
        axes.set_title(title, fontsize=9)
        frame_cube(axes, vertices, 0.38)
    figure.suptitle(f"Best grasp of each style on the {obj.name} (μ = {friction})")
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


def main(argv=None):
    args = object_diagram_arguments(
        __doc__.splitlines()[0], argv,
        lambda parser: parser.add_argument("--friction", type=float, default=0.5))
    obj = make_object(args.object)
    plan = plan_grasps(obj, friction=args.friction)
    for style in (1, 2, 3):
        best = plan.best(style)
        print(f"style {style}: " + (f"epsilon (Ferrari-Canny) {best.quality.epsilon:.4f}, "
                                    f"force closure {best.quality.force_closure}" if best else
                                    f"none: {plan.reasons[style]}"))
    if args.png:
        draw_png(args.png, obj, plan, args.friction)
        print(f"grasp_styles: wrote {args.png}")
    from pydrake.geometry import StartMeshcat

    meshcat = StartMeshcat()
    draw_meshcat(meshcat, obj, plan, args.friction, spacing=2.5 * obj.size)
    if args.test:
        return 0
    return serve(meshcat, "grasp_styles", args.duration)


if __name__ == "__main__":
    sys.exit(main())
