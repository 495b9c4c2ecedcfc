"""The tabular feature columns: the name, unit and description of each feature, described once.

A light module (no numerics imported), so that the models, the checkpoints and the docs can name the columns
without importing the feature computation (:mod:`aircraftverse.learn.features`).
"""

from __future__ import annotations

#: the speeds whose margins are features of their own
TRIM_MARGIN_SPEEDS = (0.0, 2.0, 5.0, 10.0, 20.0, 30.0, 40.0)
#: the speeds whose FDM-tolerance margins are features of their own (0: the hover the FDM judges, body pitch free)
TRIM_FDM_SPEEDS = (0.0, 2.0, 5.0, 10.0, 20.0)

#: part kinds → the classes whose pairwise overlaps are features (parts without geometry have none)
OVERLAP_CLASSES = {"propeller": "prop", "motor": "drive", "axial_flange": "drive", "side_flange": "drive",
                   "tube": "frame", "hub": "frame", "fuselage": "body", "battery": "payload", "sensor": "payload",
                   "cargo": "payload", "cargo_case": "payload", "wing": "wing", "servo": "wing"}
_OVERLAP_ORDER = ("prop", "drive", "frame", "body", "payload", "wing")
#: the (class, class) pairs, each once
OVERLAP_GROUPS = tuple((a, b) for i, a in enumerate(_OVERLAP_ORDER) for b in _OVERLAP_ORDER[i:])
#: the depth of a pair group without a pair within reach [m] (the floor of the depth features)
OVERLAP_FLOOR_M = 0.1

FEATURES: tuple = (
    ("hub_type_code", "-", "index of the hub node type in design.nodes.HUB_TYPES"),
    ("hub_arms", "-", "arm connectors of the main hub"),
    ("n_segments", "-", "distinct segment nodes of the tree"),
    ("tree_depth", "-", "deepest segment nesting (1 = terminal arms on the hub)"),
    ("is_dual_battery", "-", "1 for a dual-battery fuselage"),
    ("n_components", "-", "netlist components"),
    ("n_connections", "-", "netlist connections (undirected)"),
    ("n_propellers", "-", "propellers"),
    ("n_motors", "-", "motors"),
    ("n_wings", "-", "wings"),
    ("n_batteries", "-", "battery packs"),
    ("n_servos", "-", "servos"),
    ("n_tubes", "-", "tubes (arms and connectors)"),
    ("n_hubs", "-", "hubs, the main hub included"),
    ("n_flanges", "-", "motor flanges"),
    ("n_props_up", "-", "propellers whose thrust is within 30 deg of up"),
    ("n_props_horizontal", "-", "propellers whose thrust is within 30 deg of horizontal"),
    ("motor_mass_kg", "kg", "total motor mass"),
    ("propeller_mass_kg", "kg", "total propeller mass"),
    ("battery_mass_kg", "kg", "total battery mass"),
    ("servo_mass_kg", "kg", "total servo mass"),
    ("sensor_mass_kg", "kg", "total sensor mass"),
    ("payload_mass_kg", "kg", "cargo + cargo case"),
    ("catalog_mass_kg", "kg", "sum of the catalog masses of all bought parts"),
    ("tube_mass_kg", "kg", "tubes: length x wall area x density"),
    ("fuselage_mass_kg", "kg", "capsule shell cut flat with its solid floor, closed form"),
    ("wing_mass_kg", "kg", "wings, closed-form NACA loft volume x density"),
    ("printed_mass_kg", "kg", "3-D printed hubs and flanges: volume of their shapes x density"),
    ("mass_estimate_kg", "kg", "catalog + tubes + fuselage + wings + printed parts + fixed mass"),
    ("battery_capacity_Ah", "A*h", "capacity of one pack"),
    ("battery_voltage_V", "V", "nominal voltage (mean of the packs)"),
    ("battery_energy_Wh", "W*h", "voltage x one pack's capacity (as the FDM counts it)"),
    ("battery_energy_total_Wh", "W*h", "energy of all packs"),
    ("battery_cont_current_A", "A", "continuous current limit of one pack"),
    ("battery_peak_current_A", "A", "peak current limit of one pack"),
    ("battery_cells_series", "-", "cells in series"),
    ("motor_max_power_W", "W", "sum of the motors' maximum power"),
    ("motor_max_current_A", "A", "sum of the motors' maximum current"),
    ("motor_kv_mean_rpm_per_V", "rpm/V", "mean motor Kv"),
    ("motor_resistance_mean_ohm", "ohm", "mean winding resistance"),
    ("n_motor_cell_mismatch", "-", "motors whose cell range excludes the battery's cell count"),
    ("prop_diameter_mean_m", "m", "mean propeller diameter"),
    ("prop_diameter_max_m", "m", "largest propeller diameter"),
    ("prop_pitch_mean_m", "m", "mean propeller pitch"),
    ("prop_disc_area_m2", "m^2", "total propeller disc area"),
    ("arm_length_sum_m", "m", "total tube length"),
    ("arm_length_max_m", "m", "longest tube"),
    ("arm_length_mean_m", "m", "mean tube length"),
    ("wing_span_sum_m", "m", "total wing span"),
    ("wing_chord_sum_m", "m", "sum of the wings' mean chords"),
    ("wing_area_m2", "m^2", "total wing area (mean chord x span)"),
    ("wing_load_sum_N", "N", "sum of the wings' LOAD parameters"),
    ("wing_aspect_ratio_mean", "-", "mean span^2/area (0 without wings)"),
    ("fuselage_length_m", "m", "cylinder length + the two end caps"),
    ("fuselage_frontal_area_m2", "m^2", "pi/4 x vertical x horizontal diameter"),
    ("static_thrust_N", "N", "sum of full-throttle static thrusts"),
    ("static_thrust_up_N", "N", "upward component of the static thrust"),
    ("static_thrust_horizontal_N", "N", "horizontal component of the static thrust"),
    ("thrust_to_weight", "-", "static_thrust_up_N / (mass_estimate_kg g)"),
    ("static_power_W", "W", "electrical power at full throttle, battery side"),
    ("static_battery_current_A", "A", "battery current at full throttle"),
    ("static_current_ratio", "-", "static_battery_current_A / battery_cont_current_A"),
    ("motor_current_ratio_max", "-", "largest full-throttle motor current / its MAX_CURRENT"),
    ("power_to_weight_W_per_kg", "W/kg", "motor_max_power_W / mass_estimate_kg"),
    ("disc_loading_N_per_m2", "N/m^2", "weight / disc area of the upward propellers (0 without)"),
    ("hover_thrust_fraction", "-", "weight / static_thrust_up_N (> 1: no static hover; at most 1000)"),
    ("hover_power_W", "W", "electrical power in hover (at full throttle when it cannot hover)"),
    ("hover_battery_current_A", "A", "battery current in hover (idem)"),
    ("hover_time_estimate_s", "s", "0.8 capacity / hover current (0 when it cannot hover)"),
    ("hover_current_ratio", "-", "hover_battery_current_A / battery_cont_current_A"),
    ("energy_per_mass_Wh_per_kg", "W*h/kg", "battery_energy_Wh / mass_estimate_kg"),
    ("extent_x_m", "m", "size of the bounding box of the placed parts and discs along x"),
    ("extent_y_m", "m", "idem along y"),
    ("extent_z_m", "m", "idem along z"),
    ("prop_radius_mean_m", "m", "mean horizontal distance of the propellers from the hub axis"),
    ("cg_thrust_offset_m", "m", "horizontal distance from the estimated CG to the upward thrust centroid"),
    ("n_prop_overlaps", "-", "pairs of intersecting propeller discs"),
    ("min_prop_clearance_m", "m", "smallest centre distance minus both radii over propeller pairs"),
    ("n_prop_fuselage_overlaps", "-", "discs whose bounding box meets the fuselage's"),
    ("n_prop_wing_overlaps", "-", "(disc, wing) pairs whose bounding boxes meet"),
    ("n_prop_tube_hits", "-", "(disc, tube) pairs where the tube axis pierces the disc"),
    *((f"overlap_{a}_{b}_depth_m", "m", f"deepest penetration of a {a} part into a {b} part not meant to touch "
       f"(oriented boxes of the primitives, geometry.overlaps; negative: the gap, floored at {-OVERLAP_FLOOR_M} m)")
      for a, b in OVERLAP_GROUPS),
    *((f"overlap_{a}_{b}_n", "-", f"({a}, {b}) part pairs not meant to touch whose boxes overlap")
      for a, b in OVERLAP_GROUPS),
    ("overlap_n", "-", "part pairs not meant to touch whose boxes overlap (all classes)"),
    ("overlap_depth_max_m", "m", "deepest penetration over all those pairs"),
    ("hover_margin", "-", "largest multiple of the weight the rotors can hold level with near-zero (1 %) moments "
                          "about the estimated CG, each within its current/power-capped static thrust (LP; 0 if none)"),
    ("hover_margin_exact", "-", "the same with exactly zero moments and sideways force"),
    ("hover_margin_free", "-", "the same without the moment equations"),
    ("hover_moment_slack", "-", "smallest multiple of hover_margin's moment tolerance at which the margin reaches 1 "
                                "(0.01-100, bisection; 1000 when no allocation holds the weight)"),
    ("hover_margin_pitched_15", "-", "hover_margin with the body pitched 15 deg nose up or down (the larger)"),
    ("hover_margin_pitched_30", "-", "the same at 30 deg"),
    ("hover_margin_pitched_45", "-", "the same at 45 deg"),
    ("hover_alloc_power_W", "W", "electrical power of the least-power balanced hover allocation (0 if none)"),
    ("hover_alloc_current_A", "A", "battery current of that allocation"),
    ("hover_alloc_time_s", "s", "0.8 capacity / that current (0 when the margin is below 1)"),
    ("hover_alloc_motor_ratio_max", "-", "largest motor current / MAX_CURRENT in that allocation"),
    ("hover_alloc_battery_ratio", "-", "battery current of that allocation / continuous limit"),
    ("ff_drag_area_m2", "m^2", "forward drag area estimate: fuselage frontal area, cargo case, propulsors"),
    ("body_drag_area_x_m2", "m^2", "body drag area along x: the primitives' free-stream Cd·A per part group "
                                   "(geometry.drag.free_drag), coefficients fitted to the shielded areas"),
    ("body_drag_area_y_m2", "m^2", "the same along y"),
    ("body_drag_area_z_m2", "m^2", "the same along z"),
    ("drag_centre_dx_m", "m", "x of the body drag centre (free Cd·A-weighted primitives, wings included, forward "
                              "case) minus the CG's"),
    ("drag_centre_dz_m", "m", "z of that drag centre minus the CG's (CAD z down)"),
    ("inertia_xx_kg_m2", "kg*m^2", "roll inertia about the estimated CG (parts as point masses)"),
    ("inertia_yy_kg_m2", "kg*m^2", "pitch inertia (idem)"),
    ("inertia_zz_kg_m2", "kg*m^2", "yaw inertia (idem)"),
    ("ff_max_speed_m_s", "m/s", "fastest speed of 1-50 m/s the rotors + wings can hold (momentum theory)"),
    ("ff_max_distance_m", "m", "largest speed x endurance over 1-50 m/s (momentum theory estimate)"),
    ("ff_speed_at_max_distance_m_s", "m/s", "speed of that estimate"),
    ("ff_power_at_10_m_s_W", "W", "estimated electrical power at 10 m/s (0 when it cannot fly 10 m/s)"),
    *((f"trim_margin_v{int(v)}", "-", f"best trim LP margin over the pitch grid at {int(v)} m/s in the 300 m turn: "
       "multiple of the (weight + turn load, body drag, wing forces) balance the rotors and wing controls can hold, "
       "moments included (1 = just trims)") for v in TRIM_MARGIN_SPEEDS),
    ("trim_margin_max", "-", "largest trim LP margin over the speed grid 0-50 m/s"),
    ("trim_n_speeds", "-", "grid speeds (0, 2, 5, 10, ..., 50 m/s) whose trim LP margin is at least 1"),
    ("trim_min_speed_m_s", "m/s", "slowest of them (0 when none)"),
    ("trim_max_speed_m_s", "m/s", "fastest of them (0 when none)"),
    ("trim_max_distance_m", "m", "largest speed x 0.8 capacity / current of the least-power trim allocation"),
    ("trim_speed_at_max_distance_m_s", "m/s", "speed of that distance"),
    ("trim_pitch_at_max_distance_deg", "deg", "body pitch of that trim (the centre of its LP's pitch interval)"),
    ("trim_power_at_max_distance_W", "W", "electrical power of that trim (static propeller curves)"),
    ("trim_time_at_max_distance_s", "s", "flight time of that trim"),
    *((f"trim_fdm_margin_v{int(v)}", "-", f"trim LP margin at {int(v)} m/s (best grid pitch of trim_margin) with the "
       "FDM's own trim tolerance: every body acceleration within 0.01 m/s^2 or rad/s^2 (inertia estimate), "
       "body drag at its drag centre") for v in TRIM_FDM_SPEEDS),
    ("trim_fdm_near_margin_v0", "-", "trim_fdm_margin_v0 with 10 x the FDM's tolerance"),
    ("trim_fdm_hover_time_s", "s", "flight time of the least-power hover trim at the FDM's tolerance, body pitch free "
                                   "(0 when trim_fdm_margin_v0 < 1)"),
    ("trim_roll_margin_max", "-", "largest trim LP margin of 2-50 m/s with the body rolled to where its rotors lift "
                                  "best (the turns' trims may roll; 0 when level lifts within 10 % as well)"),
    ("trim_roll_n_speeds", "-", "grid speeds of 2-50 m/s whose rolled trim LP margin is at least 1"),
    ("trim_roll_fdm_margin_max", "-", "trim_roll_margin_max at the FDM's own trim tolerance"),
    ("trim_roll_fdm_n_speeds", "-", "grid speeds of 2-50 m/s whose rolled FDM-tolerance margin is at least 1"),
    ("trim_roll_fdm_max_speed_m_s", "m/s", "fastest of them (0 when none)"),
    ("trim_fdm_margin_max", "-", "largest of the FDM-tolerance margins over the speed grid 2-50 m/s"),
    ("trim_fdm_n_speeds", "-", "grid speeds of 2-50 m/s whose FDM-tolerance margin is at least 1"),
    ("trim_fdm_max_speed_m_s", "m/s", "fastest of them (0 when none)"),
    ("trim_fdm_max_distance_m", "m", "largest speed x flight time of the least-power FDM-tolerance trims"),
    ("trim_fdm_near_margin_max", "-", "trim_fdm_margin_max with 10 x the FDM's tolerance (the CG and drag centre "
                                      "are estimates)"),
    ("trim_fdm_near_n_speeds", "-", "grid speeds of 2-50 m/s whose margin at 10 x the FDM's tolerance is at least 1"),
    ("trim_fdm_near_max_speed_m_s", "m/s", "fastest of them (0 when none)"),
    ("trim_fdm_near_max_distance_m", "m", "largest speed x flight time of the least-power trims at 10 x the FDM's "
                                          "tolerance"),
    ("trim_root_n_speeds", "-", "grid speeds of 2-50 m/s with a trim solved with the rotors' tabulated torque "
                                "(a root of at most 6 free variables at the speed's best pitch or a grid pitch of "
                                "loose margin >= 0.5) within the FDM's tolerance and the thrust caps"),
    ("trim_root_slack_max", "-", "largest slack of those roots' variables in their ranges (x/cap and 1 - x/cap; "
                                 "< 0 outside; -1 when no root is within the tolerance)"),
    ("trim_root_max_distance_m", "m", "largest speed x flight time of the roots within the caps"),
)
FEATURE_NAMES: tuple = tuple(name for name, _u, _d in FEATURES)
#: the balance-LP features (hover allocation, trim grid): "ours" uses them, the ``gbm`` baseline does not
PHYSICS_FEATURES: tuple = tuple(n for n in FEATURE_NAMES
                                if n.startswith(("hover_margin", "hover_moment", "hover_alloc_", "trim_")))
#: the part-overlap features (geometry.overlaps): "ours" uses them, the ``gbm`` baseline does not
OVERLAP_FEATURES: tuple = tuple(n for n in FEATURE_NAMES if n.startswith("overlap_"))
#: the plain tabular features (counts, totals, catalog figures, static propulsion, layout) of the baseline
BASIC_FEATURES: tuple = tuple(n for n in FEATURE_NAMES if n not in PHYSICS_FEATURES and n not in OVERLAP_FEATURES)
FEATURE_UNITS: dict = {name: unit for name, unit, _d in FEATURES}
