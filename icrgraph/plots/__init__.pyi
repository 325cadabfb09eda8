from ._analyses import plot_before_after as plot_before_after
from ._analyses import plot_centrode as plot_centrode
from ._analyses import plot_self_motion as plot_self_motion
from ._analyses import plot_singularity_map as plot_singularity_map
from ._analyses import plot_toggles as plot_toggles
from ._animations import animate_centrode as animate_centrode
from ._animations import animate_plan as animate_plan
from ._animations import animate_self_motion as animate_self_motion
from ._animations import animation_suffixes as animation_suffixes
from ._base import FIGURE_SUFFIXES as FIGURE_SUFFIXES
from ._base import LINK_COLOURS as LINK_COLOURS
from ._base import save as save
from ._base import style as style
from ._mechanism import plot_circle_diagram as plot_circle_diagram
from ._mechanism import plot_mechanism as plot_mechanism
from ._mechanism import svg as svg
from ._plans import METHOD_COLOURS as METHOD_COLOURS
from ._plans import plot_plan_clearance as plot_plan_clearance
from ._plans import plot_plan_path as plot_plan_path
from ._plans import plot_plans as plot_plans
from ._viewer import View as View
from ._viewer import view as view
from ._viewer import view_data as view_data

__all__ = [
    "FIGURE_SUFFIXES",
    "LINK_COLOURS",
    "METHOD_COLOURS",
    "View",
    "animate_centrode",
    "animate_plan",
    "animate_self_motion",
    "animation_suffixes",
    "plot_before_after",
    "plot_centrode",
    "plot_circle_diagram",
    "plot_mechanism",
    "plot_plan_clearance",
    "plot_plan_path",
    "plot_plans",
    "plot_self_motion",
    "plot_singularity_map",
    "plot_toggles",
    "save",
    "style",
    "svg",
    "view",
    "view_data",
]
