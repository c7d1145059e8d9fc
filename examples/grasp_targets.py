"""The hand posed at each style's grasp target around an object (sec. 8).

    python examples/grasp_targets.py --object bottle               # Meshcat, until Ctrl-C
    python examples/grasp_targets.py --object cylinder --png targets.png --test

Meshcat shows one object and one Barrett hand (the Drake model) per style, side by side,
the fingertips on their contacts (style 2: the fingers wrapped as the TorqueSwitch
leaves them); the PNG draws the same with the CGA skeleton of the hand. Runs headless:
Meshcat serves on localhost.
"""

import sys

import numpy as np

from drake_grasp.grasping import build_target_catalog
from drake_grasp.hand import BarrettKinematics
from drake_grasp.objects import make_object
from serving import frame_cube, object_diagram_arguments, serve

COLORS = {1: "tab:red", 2: "tab:green", 3: "tab:blue"}


def first_targets(catalog):
    """The best target of each style that has one, style order."""
    return [catalog.for_style(style)[0] for style in (1, 2, 3) if catalog.for_style(style)]


def draw_png(path, obj, targets, catalog):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kinematics = BarrettKinematics()
    vertices, triangles = obj.mesh(32)
    figure = plt.figure(figsize=(5 * max(len(targets), 1), 5))
    for column, target in enumerate(targets):
        axes = figure.add_subplot(1, len(targets), column + 1, projection="3d")
        axes.plot_trisurf(*vertices.T, triangles=triangles, color=(0.95, 0.55, 0.2),
                          alpha=0.3, linewidth=0)
        T = target.T_OH
        hand = kinematics.forward(target.joints)     # where the fingers stop
        p = kinematics.params
        half_x, half_y = 0.845 * p.palm_radius, 0.51 * p.palm_radius   # the SDF's plate
        palm = np.array([[x, y, p.Dw - p.palm_depth]
                         for x, y in ((-half_x, -half_y), (half_x, -half_y), (half_x, half_y),
                                      (-half_x, half_y), (-half_x, -half_y))])
        palm = palm @ T[:3, :3].T + T[:3, 3]
        axes.plot(*palm.T, color="k", linewidth=1.5)
        for k in range(3):
            base = hand.axes[k, 0].point * [1, 1, 0] + [0, 0, kinematics.params.Dw]
            chain = np.vstack([base, hand.joint_points[k], hand.fingertips[k]])
            chain = chain @ T[:3, :3].T + T[:3, 3]
            axes.plot(*chain.T, color=COLORS[target.style], linewidth=2.5)
            axes.scatter(*target.grasp.contacts[k], color="k", s=20)
        axes.set_title(f"style {target.style}: q = "
                       + ", ".join(f"{a:.0f}°" for a in np.degrees(target.q))
                       + f"\nmax fingertip residual {1000 * target.residuals.max():.3f} mm",
                       fontsize=9)
        frame_cube(axes, np.vstack([vertices, palm]), 0.55)
    figure.suptitle(f"Grasp targets on the {obj.name}" + (
        "" if not catalog.reasons else "   (no target: " + ", ".join(
            f"style {s}" for s in sorted(catalog.reasons)) + ")"))
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


def draw_meshcat(meshcat, grasps, spacing):
    """[(object, target)] in a row along x, each object with a Barrett hand at its target
    (the Drake models)."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from pydrake.geometry import MeshcatVisualizer
    from pydrake.systems.framework import DiagramBuilder

    from drake_grasp.hand import add_barrett_hand, set_hand_positions
    from drake_grasp.objects import object_sdf

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=0.001, discrete_contact_approximation="sap"), builder)
    hands = []
    for column, (obj, target) in enumerate(grasps):
        X_WO = RigidTransform([(column - (len(grasps) - 1) / 2) * spacing, 0.0, 0.0])
        (instance,) = Parser(plant, f"object_{column}").AddModels(str(object_sdf(obj)))
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(obj.name, instance), X_WO)
        hand = add_barrett_hand(plant, plant.world_frame(), X_WO @ target.X_OH,
                                name=f"hand_{column}_style_{target.style}")
        hands.append((hand, target))
    plant.Finalize()
    MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    for hand, target in hands:
        set_hand_positions(plant, plant_context, hand, target.joints)
    meshcat.SetProperty("/Grid", "visible", False)
    diagram.ForcedPublish(context)


def main(argv=None):
    args = object_diagram_arguments(__doc__.splitlines()[0], argv)
    obj = make_object(args.object)
    catalog = build_target_catalog(obj)
    targets = first_targets(catalog)
    for target in targets:
        print(f"style {target.style}: q (deg) {np.degrees(target.q).round(1)}, "
              f"max fingertip residual {1000 * target.residuals.max():.4f} mm")
    for style, reason in sorted(catalog.reasons.items()):
        print(f"style {style}: none: {reason}")
    if args.png:
        draw_png(args.png, obj, targets, catalog)
        print(f"grasp_targets: wrote {args.png}")
    from pydrake.geometry import StartMeshcat

    meshcat = StartMeshcat()
    draw_meshcat(meshcat, [(obj, target) for target in targets], spacing=0.45)
    if args.test:
        return 0
    return serve(meshcat, "grasp_targets", args.duration)


if __name__ == "__main__":
    sys.exit(main())
