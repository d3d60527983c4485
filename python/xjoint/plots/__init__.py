"""Figures of what the API computes, drawn with Matplotlib. Every function takes the data it
draws (computed by the caller) and returns the Matplotlib ``Figure``; one that draws on a single
axes, or on a known number of them, takes ``ax=`` (the caller's axes, and then returns
``ax.figure``; a new figure only when ``ax`` is None). Saving is the caller's:
``fig.savefig(path)``. Angles are shown in degrees.

- :mod:`xjoint.plots.robot`: :func:`robot_figure` (bars, springs, cables in their colours, end
  effector), :func:`configurations_figure`, :func:`cable_paths`;
- :mod:`xjoint.plots.runs`: :func:`runs_figure` (the panels of a scenario's runs),
  :func:`two_plants_figure` (a run on the xjoint and on the MuJoCo plant);
- :mod:`xjoint.plots.maps`: :func:`map_figure` (stability maps in joint and task space),
  :func:`map_line_figure`, :func:`map_sections_figure`;
- :mod:`xjoint.plots.workspace`: :func:`workspace_figure`;
- :mod:`xjoint.plots.studies`: :func:`spring_study_figure`, :func:`routing_study_figure`,
  :func:`cable_count_study_figure` (design studies);
- :mod:`xjoint.plots.ident`: :func:`identification_figure`;
- :mod:`xjoint.plots.latency`: :func:`latency_figure` (the C ABI's latency histograms);
- :mod:`xjoint.plots.spatial`: :func:`spatial_robot_figure`, :func:`spatial_run_figure` (two
  projections), :func:`omega_map_figure` (stability over the base rate), :func:`target_map_figure` (over two targets);
- :mod:`xjoint.plots.plan`: :func:`velocity_profile_figure`, :func:`strike_figure`,
  :func:`tracking_tensions_figure`, :func:`stability_along_figure` (planned fast motions).

The figures of the papers' items are the report's (:mod:`xjoint.report.figures`); this package
imports the API only. The former names (``draw_robot``, ``save_drawing``, the ``plot_*``
functions that wrote a file and returned its name, ``map_figure(folder, robot, maps, name)``,
``det_jc_at_equilibria``) still work for one release: each warns (:class:`DeprecationWarning`,
naming its successor) and still does what it did.

>>> import matplotlib
>>> matplotlib.use("Agg")
>>> import xjoint
>>> from xjoint.plots import robot_figure
>>> fig = robot_figure(xjoint.Robot.preset("3j3c-prototype"), [0.2, 0.3, -0.4])
>>> fig.savefig("3j3c.png")  # doctest: +SKIP
"""

from ._deprecated import (
    det_jc_at_equilibria,
    draw_robot,
    plot_cable_count_study,
    plot_cobot_steps,
    plot_configurations,
    plot_contact_spikes,
    plot_fmin_sweep,
    plot_friction_map,
    plot_identification,
    plot_latency,
    plot_map_line,
    plot_map_sections,
    plot_routing_study,
    plot_runs,
    plot_spring_study,
    plot_sweep_2j2c,
    plot_two_plants,
    plot_wall_paths,
    plot_workspace,
    save_drawing,
)
from .ident import identification_figure
from .latency import latency_figure
from .maps import MapStar, map_figure, map_line_figure, map_sections_figure
from .plan import stability_along_figure, strike_figure, tracking_tensions_figure, velocity_profile_figure
from .robot import cable_paths, configurations_figure, robot_figure
from .runs import runs_figure, two_plants_figure
from .spatial import omega_map_figure, spatial_robot_figure, spatial_run_figure, target_map_figure
from .studies import cable_count_study_figure, routing_study_figure, spring_study_figure
from .workspace import workspace_figure

__all__ = [
    "robot_figure", "configurations_figure", "cable_paths", "runs_figure", "two_plants_figure", "map_figure",
    "map_line_figure", "map_sections_figure", "MapStar", "workspace_figure", "spring_study_figure",
    "routing_study_figure", "cable_count_study_figure", "identification_figure", "latency_figure", "spatial_robot_figure",
    "spatial_run_figure", "omega_map_figure", "target_map_figure", "velocity_profile_figure", "strike_figure",
    "tracking_tensions_figure", "stability_along_figure",
    # deprecated, for one release
    "draw_robot", "save_drawing", "plot_runs", "plot_map_line", "plot_map_sections", "plot_workspace",
    "plot_identification", "plot_latency", "plot_configurations", "plot_two_plants", "plot_spring_study",
    "plot_routing_study", "plot_cable_count_study", "plot_fmin_sweep", "plot_sweep_2j2c", "plot_friction_map",
    "plot_wall_paths", "plot_contact_spikes", "plot_cobot_steps", "det_jc_at_equilibria",
]
