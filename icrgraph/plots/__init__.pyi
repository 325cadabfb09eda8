from ._figures import animate_plan as animate_plan
from ._figures import animate_self_motion as animate_self_motion
from ._figures import animation_suffixes as animation_suffixes
from ._figures import plot_before_after as plot_before_after
from ._figures import plot_circle_diagram as plot_circle_diagram
from ._figures import plot_mechanism as plot_mechanism
from ._figures import plot_plan_clearance as plot_plan_clearance
from ._figures import plot_plan_path as plot_plan_path
from ._figures import plot_plans as plot_plans
from ._figures import plot_self_motion as plot_self_motion
from ._figures import plot_singularity_map as plot_singularity_map
from ._figures import save as save
from ._figures import style as style
from ._figures import svg as svg
from ._viewer import View as View
from ._viewer import view as view
from ._viewer import view_data as view_data

__all__ = [
    "View",
    "animate_plan",
    "animate_self_motion",
    "animation_suffixes",
    "plot_before_after",
    "plot_circle_diagram",
    "plot_mechanism",
    "plot_plan_clearance",
    "plot_plan_path",
    "plot_plans",
    "plot_self_motion",
    "plot_singularity_map",
    "save",
    "style",
    "svg",
    "view",
    "view_data",
]
