# What the mechanics core predicts for a planned gait (dissertation eqs 6.1-6.5).
# Names of the fiber coordinates, e.g. ['x', 'y', 'theta'] for SE(2).
string[] fiber_coordinates
# Net fiber displacement per cycle, starting at the identity with zero momentum (one entry per
# fiber coordinate).
float64[] net_displacement_per_cycle
# Net fiber displacement at the end of the planned trajectory (the approach from the current
# joints, all requested cycles and the departure to rest), starting at the identity at rest.
float64[] net_displacement
# Geometric phase I_GEO = closed integral of -A dr over one cycle (body frame, eq 6.2).
float64[] i_geo
# Dynamic phase I_DYN = integral of Gamma_bar rho dt over one cycle (body frame, eq 6.3).
float64[] i_dyn
# Gait class: 'kinematic', 'purely_dynamic' or 'kinodynamic' (Sections 6.3-6.4).
string gait_type
# Smallest |singular value| of the model along the trajectory (the core's normalised measure
# that vanishes on the singular set, CompiledModel.singular_value); inf if none.
float64 min_singular_distance
# What was planned: system, gait name, number of cycles, seconds per cycle, and the duration of
# the approach segment that precedes the first cycle in the published trajectory.
string system
string gait
uint32 cycles
float64 period
float64 approach_duration
# Predicted displacement of each cycle of this trajectory, g_k^-1 g_(k+1) in the body frame at
# the cycle's start (approach and accumulated momentum included), row-major:
# cycles x len(fiber_coordinates). For a system with momentum the cycles differ.
float64[] cycle_displacements
