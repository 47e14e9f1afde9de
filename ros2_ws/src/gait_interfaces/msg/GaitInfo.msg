# One gait of the gait library (dissertation Chapters 7-9).
# Gait name, unique per system, e.g. 'kd_phi3'.
string name
# Mechanics-core system id the gait belongs to.
string system
# One-line human description.
string description
# Where the gait comes from in the dissertation, e.g. 'Table 7.14'.
string source
# The thesis' claim: which fiber direction moves and with which sign, e.g. '+theta'.
string claim
# Gait class: 'kinematic', 'purely_dynamic' or 'kinodynamic'.
string gait_type
# True when the gait had to be reconstructed (the thesis' formula is lost or garbled).
bool reconstruction
# Expressions in t per base variable, where the gait is an expression gait (else empty).
string[] expressions
