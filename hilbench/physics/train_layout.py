"""Layouts of the train model's flat arrays: state ``x``, parameters ``p``, outputs ``y``.

Numbering (CONTRACTS.md): car k = 0..2, bogie b = 0..5 (car b//2), axle a = 0..11 (bogie a//2),
front to rear.  Each array is declared once below as a :class:`~hilbench.layout.Block`; the
index constants (module-level ints: compile-time constants inside numba kernels), the named
views (``train_output_view(y).speed_m_s``, ``car_dof_view(x, X_Q0, N_CARS).body_x_m``) and
the tables below are generated from it by ``python -m hilbench.layout`` (this module imports
no numba: a kernel wraps a view in ``njit`` where it uses one, as ``control.inputs`` does).

State ``x`` (length ``int(p[P_N_X])``); the body coordinates of car k are
``X_Q0 + DOF_PER_CAR·k + d`` (their rates at ``X_QD0 + ...``), d from ``CAR_DOF``
(z, θ from static equilibrium; x from the start position); the energy accumulators are
energy removed from the mechanics (J, ≥ 0 except gravity); the dead-time ring buffer of car k
is at ``X_RING0 + k·cap + i`` (cap = ``int(p[P_RING_CAP])``):

.. >>> table TRAIN_X
===========  =====  ==========  ===================================================================
constant     at     unit        meaning
===========  =====  ==========  ===================================================================
X_Q0         0+27   m, rad      body_q: body coordinates, DOF_PER_CAR per car (CAR_DOF)
X_QD0        27+27  m/s, rad/s  body_qd: their rates
X_WX0        54+12  m           wheel_x_m: wheelset x_w
X_WV0        66+12  m/s         wheel_v_m_s: wheelset ẋ_w
X_WOM0       78+12  rad/s       wheel_omega_rad_s: wheelset Ω (+ rolling forward)
X_WMODE0     90+12  0/1         wheel_mode: MODE_ROLL (rail contact sticks) / MODE_SLIDE
X_EF0        102+3  N           ebrake_force_n: achieved electric brake force of car k at the rail
X_RING_POS   105                ring_pos: write index of the electric-brake dead-time ring buffer
X_TIME       106    s           time_s: simulated time since train_initial_state
X_W_SHOE     107    J           w_shoe_j: friction brake (shoe/pad) work at the shoe slip
X_W_EBRAKE   108    J           w_ebrake_j: electric brake work
X_W_SLIDE    109    J           w_slide_j: wheel–rail slide dissipation (incl. re-stick impacts)
X_W_DAMPER   110    J           w_damper_j: viscous damper dissipation
X_W_RESIST   111    J           w_resist_j: running-resistance work
X_E_GRAVITY  112    J           e_gravity_j: potential energy gained on the gradient (< 0 downhill)
X_RING0      113..  N           ebrake_ring_n: dead-time ring buffers, P_RING_CAP slots per car
===========  =====  ==========  ===================================================================
.. <<< table TRAIN_X

Body coordinates of one car (``d``):

.. >>> table CAR_DOF
========  ==  ====  ======================================================
constant  at  unit  meaning
========  ==  ====  ======================================================
D_XC      0   m     body_x_m: car body x
D_ZC      1   m     body_z_m: car body z
D_TC      2   rad   body_pitch_rad: car body θ
D_XB      3   m     bogie0_x_m: front bogie frame x (bogie i at D_XB + 3i)
D_ZB      4   m     bogie0_z_m: front bogie frame z
D_TB      5   rad   bogie0_pitch_rad: front bogie frame θ
D_XB1     6   m     bogie1_x_m: rear bogie frame x
D_ZB1     7   m     bogie1_z_m: rear bogie frame z
D_TB1     8   rad   bogie1_pitch_rad: rear bogie frame θ
========  ==  ====  ======================================================
.. <<< table CAR_DOF

Parameters ``p``: the global block, then one block per car at ``P_CAR0 + k·P_CAR_STRIDE``
(per-element values already summed; the last ones derived at pack time, so the step kernel
multiplies instead of dividing):

.. >>> table TRAIN_P
=============  ==  =======  ============================================================
constant       at  unit     meaning
=============  ==  =======  ============================================================
P_G_COS        0   m/s²     g_cos_m_s2: g·cos(α)
P_G_SIN        1   m/s²     g_sin_m_s2: g·sin(α), α > 0 uphill
P_K_CP         2   N/m      coupler_k_n_m: coupler stiffness
P_C_CP         3   N·s/m    coupler_c_n_s_m: coupler damping
P_DAVIS_A      4   N        davis_a_n: running resistance A
P_DAVIS_B      5   N·s/m    davis_b_n_s_m: running resistance B
P_DAVIS_C      6   N·s²/m²  davis_c_n_s2_m2: running resistance C
P_ADH_FIXED    7            adhesion_fixed: fixed μ (> 0) or 0 → scaled Curtius–Kniffler
P_ADH_SCALE    8            adhesion_scale: factor on μ_CK
P_POLACH_A     9            polach_a: Polach A
P_POLACH_B     10  s/m      polach_b_s_m: Polach B
P_RING_CAP     11           ring_cap: dead-time ring-buffer slots per car
P_N_X          12           n_x: state length
P_STEP_NOM     13  s        step_nom_s: nominal step the ring buffer was sized for
P_P_ATM        14  Pa       p_atm_pa: atmospheric pressure
P_M_TOTAL      15  kg       mass_total_kg: total translating mass
P_M_EFF_TOTAL  16  kg       mass_eff_total_kg: total mass + Σ J_eff/Rw²
=============  ==  =======  ============================================================
.. <<< table TRAIN_P

.. >>> table TRAIN_P_CAR
================  ====  =========  ========================================================================================
constant          at    unit       meaning
================  ====  =========  ========================================================================================
C_MOTORED         0     0/1        motored: motor car
C_MC              1     kg         body_mass_kg: body mass
C_JC              2     kg·m²      body_pitch_inertia_kg_m2: body pitch inertia
C_HC              3     m          body_h_m: Hc
C_MB              4     kg         frame_mass_kg: bogie frame mass
C_JB              5     kg·m²      frame_pitch_inertia_kg_m2: frame pitch inertia
C_HB              6     m          frame_h_m: Hb
C_MW              7     kg         wheelset_mass_kg: wheelset mass
C_JW              8     kg·m²      wheelset_inertia_kg_m2: J_eff = J_w + i_g²·J_rotor
C_RW              9     m          wheel_radius_m: Rw
C_LC              10    m          body_half_base_m: Lc
C_LB              11    m          bogie_half_base_m: lb
C_HBC1            12    m          hbc_front_m: Hbc front bogie
C_HBC2            13    m          hbc_rear_m: Hbc rear bogie
C_HCP             14    m          coupler_h_m: Hcp
C_KPX             15    N/m        primary_kx_n_m: primary longitudinal stiffness per wheelset
C_CPX             16    N·s/m      primary_cx_n_s_m: its damping
C_KPZ             17    N/m        primary_kz_n_m: primary vertical stiffness per wheelset
C_CPZ             18    N·s/m      primary_cz_n_s_m: its damping
C_KSX             19    N/m        secondary_kx_n_m: secondary longitudinal per bogie: rod + air-spring shear
C_CSX             20    N·s/m      secondary_cx_n_s_m: its damping
C_KSZ             21    N/m        secondary_kz_n_m: secondary vertical per bogie
C_CSZ             22    N·s/m      secondary_cz_n_s_m: its damping
C_FPZ0            23    N          primary_load_n: static primary load per wheelset
C_FSZ0            24    N          secondary_load_n: static secondary load per bogie
C_AS_AREA         25    m²         air_spring_area_m2: total air-spring effective area of the car
C_BC_AREA         26    m²         bc_area_m2: A_p
C_BC_FRS          27    N          bc_spring_n: F_rs
C_BC_GAIN         28               bc_gain: i_r·η_r
C_BC_UNITS        29               bc_units: n_u per wheelset
C_RBR             30    m          brake_radius_m: Rbr
C_E_DEAD          31    s          ebrake_dead_s: electric brake dead time
C_E_LAG           32    s          ebrake_lag_s: electric brake lag
C_E_F0            33    N          ebrake_f0_n: electric brake force limit
C_E_P             34    W          ebrake_power_w: electric brake power limit
C_E_VF1           35    m/s        ebrake_fade_v1_m_s: fade start
C_E_VF0           36    m/s        ebrake_fade_v0_m_s: fade end
C_REBR            37    m          ebrake_radius_m: electric brake radius
C_RES_SHARE       38               resistance_share: share of the train running resistance per axle of this car
C_N_STATIC        39    N          axle_static_load_n: static rail load per axle
C_MCAR            40    kg         car_mass_kg: car mass: body + 2 frames + 4 wheelsets
C_MEFF            41    kg         car_mass_eff_kg: car mass + 4·J_eff/Rw²
C_MU_N            42               mu_points: number of μ_s(v) points
C_MU_V0           43+8  m/s        mu_speed_m_s: speeds of the μ_s(v) table
C_MU0             51+8             mu: μ values (table × friction_level)
C_E_RAIL_PER_REP  59               ebrake_rail_per_reported: electric rail force per unit the TCU reports
C_AERO_SHARE      60               aero_share: share of the train's aerodynamic drag C·v² on this car's body
C_E_ALPHA_NOM     61               ebrake_alpha_nom: 1 − exp(−step/T_e) at the nominal step P_STEP_NOM
C_E_ND_NOM        62               ebrake_dead_steps: dead time in nominal steps, at most ring capacity − 1
C_INV_MC          63    1/kg       inv_body_mass: 1/body mass
C_INV_JC          64    1/(kg·m²)  inv_body_pitch_inertia: 1/body pitch inertia
C_INV_MB          65    1/kg       inv_frame_mass: 1/frame mass
C_INV_JB          66    1/(kg·m²)  inv_frame_pitch_inertia: 1/frame pitch inertia
C_INV_MW          67    1/kg       inv_wheelset_mass: 1/wheelset mass
C_INV_JW          68    1/(kg·m²)  inv_wheelset_inertia: 1/J_eff
C_INV_RW          69    1/m        inv_wheel_radius: 1/Rw
C_INV_ROLL        70               inv_roll: 1/(J_eff + m_w·Rw²): F_cr = (J·F_e + m·Rw·T)·this
C_MU_SLOPE        71+8  s/m        mu_slope: slope of the μ_s(v) segment ending at point i (slot 0 and beyond the table: 0)
================  ====  =========  ========================================================================================
.. <<< table TRAIN_P_CAR

Outputs ``y``; the energies (``e_kinetic_j`` to ``e_gravity_j``) are evaluated on entry (time
``time_s − dt``), a consistent snapshot for the energy balance:

.. >>> table TRAIN_Y
===================  ======  ======  ===================================================================
constant             at      unit    meaning
===================  ======  ======  ===================================================================
Y_SPEED              0       m/s     speed_m_s: lead car body speed
Y_ACCEL              1       m/s²    accel_m_s2: lead car body acceleration over the step (+ forward)
Y_DISTANCE           2       m       distance_m: lead car body position
Y_TIME               3       s       time_s: simulated time
Y_ACCEL_COM          4       m/s²    accel_com_m_s2: acceleration of the train's centre of mass
Y_BRAKE_FORCE        5       N       brake_force_n: total retarding brake force Σ(T_p + T_e)/Rw
Y_RAIL_FORCE         6       N       rail_force_n: Σ F_r (+ retarding)
Y_ADHESION_FORCE     7       N       adhesion_force_n: Σ μ_max·N
Y_E_KINETIC          8       J       e_kinetic_j: kinetic energy incl. rotating masses (on entry)
Y_E_SPRING           9       J       e_spring_j: elastic energy of all springs (on entry)
Y_W_SHOE             10      J       w_shoe_j: X_W_SHOE on entry
Y_W_EBRAKE           11      J       w_ebrake_j: X_W_EBRAKE on entry
Y_W_SLIDE            12      J       w_slide_j: X_W_SLIDE on entry
Y_W_DAMPER           13      J       w_damper_j: X_W_DAMPER on entry
Y_W_RESIST           14      J       w_resist_j: X_W_RESIST on entry
Y_E_GRAVITY          15      J       e_gravity_j: X_E_GRAVITY on entry
Y_STOPPED            16      0/1     stopped: 1.0 when every wheelset is at rest (ẋ_w = Ω = 0)
Y_AXLE_SPEED0        20+12   m/s     axle_speed_m_s: Ω·Rw
Y_AXLE_LOAD0         32+12   N       axle_load_n: rail normal force N
Y_SLIP0              44+12           slip: (ẋ_w − ΩRw)/ẋ_w
Y_RAIL_FORCE0        56+12   N       axle_rail_force_n: F_r (+ retarding)
Y_MU_LIMIT0          68+12           mu_limit: μ_max at the axle
Y_BRAKE_TORQUE0      80+12   N·m     brake_torque_n_m: applied friction-brake torque
Y_ETORQUE0           92+12   N·m     etorque_n_m: applied electric torque
Y_SLIDING0           104+12  0/1     sliding: 1.0 while the axle slides
Y_EBRAKE_ACHIEVED0   116+3   N       ebrake_achieved_n: achieved electric brake force per car
Y_EBRAKE_AVAILABLE0  119+3   N       ebrake_available_n: available electric brake force per car
Y_AIR_SPRING_P0      122+3   Pa      air_spring_pa: air-spring pressure, absolute (load-weighing signal)
Y_CAR_MASS0          125+3   kg      car_mass_kg: car mass
Y_COUPLER_FORCE0     128+2   N       coupler_force_n: coupler force (tension > 0)
Y_GEN_FORCE0         130+27  N, N·m  gen_force: generalized forces on the 27 body DOF
===================  ======  ======  ===================================================================
.. <<< table TRAIN_Y
"""

from __future__ import annotations

from typing import NamedTuple

from hilbench.layout import Block, Field, FloatArray
from hilbench.physics.train_params import MAX_MU_POINTS

N_CARS = 3
N_BOGIES = 6
N_AXLES = 12
N_BODY_DOF = 27

MODE_ROLL = 0.0
MODE_SLIDE = 1.0

CAR_DOF = Block(
    "CAR_DOF",
    (
        Field("body_x_m", "D_XC", unit="m", doc="car body x"),
        Field("body_z_m", "D_ZC", unit="m", doc="car body z"),
        Field("body_pitch_rad", "D_TC", unit="rad", doc="car body θ"),
        Field("bogie0_x_m", "D_XB", unit="m", doc="front bogie frame x (bogie i at D_XB + 3i)"),
        Field("bogie0_z_m", "D_ZB", unit="m", doc="front bogie frame z"),
        Field("bogie0_pitch_rad", "D_TB", unit="rad", doc="front bogie frame θ"),
        Field("bogie1_x_m", "D_XB1", unit="m", doc="rear bogie frame x"),
        Field("bogie1_z_m", "D_ZB1", unit="m", doc="rear bogie frame z"),
        Field("bogie1_pitch_rad", "D_TB1", unit="rad", doc="rear bogie frame θ"),
    ),
    size_const="DOF_PER_CAR",
    view="CarDofView",
    repeated=True,
)

TRAIN_X = Block(
    "TRAIN_X",
    (
        Field("body_q", "X_Q0", N_BODY_DOF, "m, rad", "body coordinates, DOF_PER_CAR per car (CAR_DOF)"),
        Field("body_qd", "X_QD0", N_BODY_DOF, "m/s, rad/s", "their rates"),
        Field("wheel_x_m", "X_WX0", N_AXLES, "m", "wheelset x_w"),
        Field("wheel_v_m_s", "X_WV0", N_AXLES, "m/s", "wheelset ẋ_w"),
        Field("wheel_omega_rad_s", "X_WOM0", N_AXLES, "rad/s", "wheelset Ω (+ rolling forward)"),
        Field("wheel_mode", "X_WMODE0", N_AXLES, "0/1", "MODE_ROLL (rail contact sticks) / MODE_SLIDE"),
        Field("ebrake_force_n", "X_EF0", N_CARS, "N", "achieved electric brake force of car k at the rail"),
        Field("ring_pos", "X_RING_POS", doc="write index of the electric-brake dead-time ring buffer"),
        Field("time_s", "X_TIME", unit="s", doc="simulated time since train_initial_state"),
        Field("w_shoe_j", "X_W_SHOE", unit="J", doc="friction brake (shoe/pad) work at the shoe slip"),
        Field("w_ebrake_j", "X_W_EBRAKE", unit="J", doc="electric brake work"),
        Field("w_slide_j", "X_W_SLIDE", unit="J", doc="wheel–rail slide dissipation (incl. re-stick impacts)"),
        Field("w_damper_j", "X_W_DAMPER", unit="J", doc="viscous damper dissipation"),
        Field("w_resist_j", "X_W_RESIST", unit="J", doc="running-resistance work"),
        Field("e_gravity_j", "X_E_GRAVITY", unit="J", doc="potential energy gained on the gradient (< 0 downhill)"),
        Field("ebrake_ring_n", "X_RING0", 0, "N", "dead-time ring buffers, P_RING_CAP slots per car"),
    ),
    view="TrainStateView",
)

TRAIN_P = Block(
    "TRAIN_P",
    (
        Field("g_cos_m_s2", "P_G_COS", unit="m/s²", doc="g·cos(α)"),
        Field("g_sin_m_s2", "P_G_SIN", unit="m/s²", doc="g·sin(α), α > 0 uphill"),
        Field("coupler_k_n_m", "P_K_CP", unit="N/m", doc="coupler stiffness"),
        Field("coupler_c_n_s_m", "P_C_CP", unit="N·s/m", doc="coupler damping"),
        Field("davis_a_n", "P_DAVIS_A", unit="N", doc="running resistance A"),
        Field("davis_b_n_s_m", "P_DAVIS_B", unit="N·s/m", doc="running resistance B"),
        Field("davis_c_n_s2_m2", "P_DAVIS_C", unit="N·s²/m²", doc="running resistance C"),
        Field("adhesion_fixed", "P_ADH_FIXED", doc="fixed μ (> 0) or 0 → scaled Curtius–Kniffler"),
        Field("adhesion_scale", "P_ADH_SCALE", doc="factor on μ_CK"),
        Field("polach_a", "P_POLACH_A", doc="Polach A"),
        Field("polach_b_s_m", "P_POLACH_B", unit="s/m", doc="Polach B"),
        Field("ring_cap", "P_RING_CAP", doc="dead-time ring-buffer slots per car"),
        Field("n_x", "P_N_X", doc="state length"),
        Field("step_nom_s", "P_STEP_NOM", unit="s", doc="nominal step the ring buffer was sized for"),
        Field("p_atm_pa", "P_P_ATM", unit="Pa", doc="atmospheric pressure"),
        Field("mass_total_kg", "P_M_TOTAL", unit="kg", doc="total translating mass"),
        Field("mass_eff_total_kg", "P_M_EFF_TOTAL", unit="kg", doc="total mass + Σ J_eff/Rw²"),
    ),
    size=20,
    size_const="P_CAR0",
    view="TrainParamView",
)

TRAIN_P_CAR = Block(
    "TRAIN_P_CAR",
    (
        Field("motored", "C_MOTORED", unit="0/1", doc="motor car"),
        Field("body_mass_kg", "C_MC", unit="kg", doc="body mass"),
        Field("body_pitch_inertia_kg_m2", "C_JC", unit="kg·m²", doc="body pitch inertia"),
        Field("body_h_m", "C_HC", unit="m", doc="Hc"),
        Field("frame_mass_kg", "C_MB", unit="kg", doc="bogie frame mass"),
        Field("frame_pitch_inertia_kg_m2", "C_JB", unit="kg·m²", doc="frame pitch inertia"),
        Field("frame_h_m", "C_HB", unit="m", doc="Hb"),
        Field("wheelset_mass_kg", "C_MW", unit="kg", doc="wheelset mass"),
        Field("wheelset_inertia_kg_m2", "C_JW", unit="kg·m²", doc="J_eff = J_w + i_g²·J_rotor"),
        Field("wheel_radius_m", "C_RW", unit="m", doc="Rw"),
        Field("body_half_base_m", "C_LC", unit="m", doc="Lc"),
        Field("bogie_half_base_m", "C_LB", unit="m", doc="lb"),
        Field("hbc_front_m", "C_HBC1", unit="m", doc="Hbc front bogie"),
        Field("hbc_rear_m", "C_HBC2", unit="m", doc="Hbc rear bogie"),
        Field("coupler_h_m", "C_HCP", unit="m", doc="Hcp"),
        Field("primary_kx_n_m", "C_KPX", unit="N/m", doc="primary longitudinal stiffness per wheelset"),
        Field("primary_cx_n_s_m", "C_CPX", unit="N·s/m", doc="its damping"),
        Field("primary_kz_n_m", "C_KPZ", unit="N/m", doc="primary vertical stiffness per wheelset"),
        Field("primary_cz_n_s_m", "C_CPZ", unit="N·s/m", doc="its damping"),
        Field("secondary_kx_n_m", "C_KSX", unit="N/m", doc="secondary longitudinal per bogie: rod + air-spring shear"),
        Field("secondary_cx_n_s_m", "C_CSX", unit="N·s/m", doc="its damping"),
        Field("secondary_kz_n_m", "C_KSZ", unit="N/m", doc="secondary vertical per bogie"),
        Field("secondary_cz_n_s_m", "C_CSZ", unit="N·s/m", doc="its damping"),
        Field("primary_load_n", "C_FPZ0", unit="N", doc="static primary load per wheelset"),
        Field("secondary_load_n", "C_FSZ0", unit="N", doc="static secondary load per bogie"),
        Field("air_spring_area_m2", "C_AS_AREA", unit="m²", doc="total air-spring effective area of the car"),
        Field("bc_area_m2", "C_BC_AREA", unit="m²", doc="A_p"),
        Field("bc_spring_n", "C_BC_FRS", unit="N", doc="F_rs"),
        Field("bc_gain", "C_BC_GAIN", doc="i_r·η_r"),
        Field("bc_units", "C_BC_UNITS", doc="n_u per wheelset"),
        Field("brake_radius_m", "C_RBR", unit="m", doc="Rbr"),
        Field("ebrake_dead_s", "C_E_DEAD", unit="s", doc="electric brake dead time"),
        Field("ebrake_lag_s", "C_E_LAG", unit="s", doc="electric brake lag"),
        Field("ebrake_f0_n", "C_E_F0", unit="N", doc="electric brake force limit"),
        Field("ebrake_power_w", "C_E_P", unit="W", doc="electric brake power limit"),
        Field("ebrake_fade_v1_m_s", "C_E_VF1", unit="m/s", doc="fade start"),
        Field("ebrake_fade_v0_m_s", "C_E_VF0", unit="m/s", doc="fade end"),
        Field("ebrake_radius_m", "C_REBR", unit="m", doc="electric brake radius"),
        Field("resistance_share", "C_RES_SHARE", doc="share of the train running resistance per axle of this car"),
        Field("axle_static_load_n", "C_N_STATIC", unit="N", doc="static rail load per axle"),
        Field("car_mass_kg", "C_MCAR", unit="kg", doc="car mass: body + 2 frames + 4 wheelsets"),
        Field("car_mass_eff_kg", "C_MEFF", unit="kg", doc="car mass + 4·J_eff/Rw²"),
        Field("mu_points", "C_MU_N", doc="number of μ_s(v) points"),
        Field("mu_speed_m_s", "C_MU_V0", MAX_MU_POINTS, "m/s", "speeds of the μ_s(v) table"),
        Field("mu", "C_MU0", MAX_MU_POINTS, doc="μ values (table × friction_level)"),
        Field("ebrake_rail_per_reported", "C_E_RAIL_PER_REP", doc="electric rail force per unit the TCU reports"),
        Field("aero_share", "C_AERO_SHARE", doc="share of the train's aerodynamic drag C·v² on this car's body"),
        Field("ebrake_alpha_nom", "C_E_ALPHA_NOM", doc="1 − exp(−step/T_e) at the nominal step P_STEP_NOM"),
        Field("ebrake_dead_steps", "C_E_ND_NOM", doc="dead time in nominal steps, at most ring capacity − 1"),
        Field("inv_body_mass", "C_INV_MC", unit="1/kg", doc="1/body mass"),
        Field("inv_body_pitch_inertia", "C_INV_JC", unit="1/(kg·m²)", doc="1/body pitch inertia"),
        Field("inv_frame_mass", "C_INV_MB", unit="1/kg", doc="1/frame mass"),
        Field("inv_frame_pitch_inertia", "C_INV_JB", unit="1/(kg·m²)", doc="1/frame pitch inertia"),
        Field("inv_wheelset_mass", "C_INV_MW", unit="1/kg", doc="1/wheelset mass"),
        Field("inv_wheelset_inertia", "C_INV_JW", unit="1/(kg·m²)", doc="1/J_eff"),
        Field("inv_wheel_radius", "C_INV_RW", unit="1/m", doc="1/Rw"),
        Field("inv_roll", "C_INV_ROLL", doc="1/(J_eff + m_w·Rw²): F_cr = (J·F_e + m·Rw·T)·this"),
        Field(
            "mu_slope",
            "C_MU_SLOPE",
            MAX_MU_POINTS,
            "s/m",
            "slope of the μ_s(v) segment ending at point i (slot 0 and beyond the table: 0)",
        ),  # fmt: skip
    ),
    size=80,
    size_const="P_CAR_STRIDE",
    view="TrainCarParamView",
)

TRAIN_Y = Block(
    "TRAIN_Y",
    (
        Field("speed_m_s", "Y_SPEED", unit="m/s", doc="lead car body speed"),
        Field("accel_m_s2", "Y_ACCEL", unit="m/s²", doc="lead car body acceleration over the step (+ forward)"),
        Field("distance_m", "Y_DISTANCE", unit="m", doc="lead car body position"),
        Field("time_s", "Y_TIME", unit="s", doc="simulated time"),
        Field("accel_com_m_s2", "Y_ACCEL_COM", unit="m/s²", doc="acceleration of the train's centre of mass"),
        Field("brake_force_n", "Y_BRAKE_FORCE", unit="N", doc="total retarding brake force Σ(T_p + T_e)/Rw"),
        Field("rail_force_n", "Y_RAIL_FORCE", unit="N", doc="Σ F_r (+ retarding)"),
        Field("adhesion_force_n", "Y_ADHESION_FORCE", unit="N", doc="Σ μ_max·N"),
        Field("e_kinetic_j", "Y_E_KINETIC", unit="J", doc="kinetic energy incl. rotating masses (on entry)"),
        Field("e_spring_j", "Y_E_SPRING", unit="J", doc="elastic energy of all springs (on entry)"),
        Field("w_shoe_j", "Y_W_SHOE", unit="J", doc="X_W_SHOE on entry"),
        Field("w_ebrake_j", "Y_W_EBRAKE", unit="J", doc="X_W_EBRAKE on entry"),
        Field("w_slide_j", "Y_W_SLIDE", unit="J", doc="X_W_SLIDE on entry"),
        Field("w_damper_j", "Y_W_DAMPER", unit="J", doc="X_W_DAMPER on entry"),
        Field("w_resist_j", "Y_W_RESIST", unit="J", doc="X_W_RESIST on entry"),
        Field("e_gravity_j", "Y_E_GRAVITY", unit="J", doc="X_E_GRAVITY on entry"),
        Field("stopped", "Y_STOPPED", unit="0/1", doc="1.0 when every wheelset is at rest (ẋ_w = Ω = 0)"),
        Field("axle_speed_m_s", "Y_AXLE_SPEED0", N_AXLES, "m/s", "Ω·Rw", at=20),
        Field("axle_load_n", "Y_AXLE_LOAD0", N_AXLES, "N", "rail normal force N"),
        Field("slip", "Y_SLIP0", N_AXLES, doc="(ẋ_w − ΩRw)/ẋ_w"),
        Field("axle_rail_force_n", "Y_RAIL_FORCE0", N_AXLES, "N", "F_r (+ retarding)"),
        Field("mu_limit", "Y_MU_LIMIT0", N_AXLES, doc="μ_max at the axle"),
        Field("brake_torque_n_m", "Y_BRAKE_TORQUE0", N_AXLES, "N·m", "applied friction-brake torque"),
        Field("etorque_n_m", "Y_ETORQUE0", N_AXLES, "N·m", "applied electric torque"),
        Field("sliding", "Y_SLIDING0", N_AXLES, "0/1", "1.0 while the axle slides"),
        Field("ebrake_achieved_n", "Y_EBRAKE_ACHIEVED0", N_CARS, "N", "achieved electric brake force per car"),
        Field("ebrake_available_n", "Y_EBRAKE_AVAILABLE0", N_CARS, "N", "available electric brake force per car"),
        Field("air_spring_pa", "Y_AIR_SPRING_P0", N_CARS, "Pa", "air-spring pressure, absolute (load-weighing signal)"),
        Field("car_mass_kg", "Y_CAR_MASS0", N_CARS, "kg", "car mass"),
        Field("coupler_force_n", "Y_COUPLER_FORCE0", N_CARS - 1, "N", "coupler force (tension > 0)"),
        Field("gen_force", "Y_GEN_FORCE0", N_BODY_DOF, "N, N·m", "generalized forces on the 27 body DOF"),
    ),
    size_const="N_Y",
    view="TrainOutputView",
)

# >>> constants CAR_DOF
D_XC = 0  # body_x_m m
D_ZC = 1  # body_z_m m
D_TC = 2  # body_pitch_rad rad
D_XB = 3  # bogie0_x_m m
D_ZB = 4  # bogie0_z_m m
D_TB = 5  # bogie0_pitch_rad rad
D_XB1 = 6  # bogie1_x_m m
D_ZB1 = 7  # bogie1_z_m m
D_TB1 = 8  # bogie1_pitch_rad rad
DOF_PER_CAR = 9
# <<< constants CAR_DOF

# >>> constants TRAIN_X
X_Q0 = 0  # body_q [27] m, rad
X_QD0 = 27  # body_qd [27] m/s, rad/s
X_WX0 = 54  # wheel_x_m [12] m
X_WV0 = 66  # wheel_v_m_s [12] m/s
X_WOM0 = 78  # wheel_omega_rad_s [12] rad/s
X_WMODE0 = 90  # wheel_mode [12] 0/1
X_EF0 = 102  # ebrake_force_n [3] N
X_RING_POS = 105  # ring_pos
X_TIME = 106  # time_s s
X_W_SHOE = 107  # w_shoe_j J
X_W_EBRAKE = 108  # w_ebrake_j J
X_W_SLIDE = 109  # w_slide_j J
X_W_DAMPER = 110  # w_damper_j J
X_W_RESIST = 111  # w_resist_j J
X_E_GRAVITY = 112  # e_gravity_j J
X_RING0 = 113  # ebrake_ring_n [tail] N
# <<< constants TRAIN_X

# >>> constants TRAIN_P
P_G_COS = 0  # g_cos_m_s2 m/s²
P_G_SIN = 1  # g_sin_m_s2 m/s²
P_K_CP = 2  # coupler_k_n_m N/m
P_C_CP = 3  # coupler_c_n_s_m N·s/m
P_DAVIS_A = 4  # davis_a_n N
P_DAVIS_B = 5  # davis_b_n_s_m N·s/m
P_DAVIS_C = 6  # davis_c_n_s2_m2 N·s²/m²
P_ADH_FIXED = 7  # adhesion_fixed
P_ADH_SCALE = 8  # adhesion_scale
P_POLACH_A = 9  # polach_a
P_POLACH_B = 10  # polach_b_s_m s/m
P_RING_CAP = 11  # ring_cap
P_N_X = 12  # n_x
P_STEP_NOM = 13  # step_nom_s s
P_P_ATM = 14  # p_atm_pa Pa
P_M_TOTAL = 15  # mass_total_kg kg
P_M_EFF_TOTAL = 16  # mass_eff_total_kg kg
P_CAR0 = 20
# <<< constants TRAIN_P

# >>> constants TRAIN_P_CAR
C_MOTORED = 0  # motored 0/1
C_MC = 1  # body_mass_kg kg
C_JC = 2  # body_pitch_inertia_kg_m2 kg·m²
C_HC = 3  # body_h_m m
C_MB = 4  # frame_mass_kg kg
C_JB = 5  # frame_pitch_inertia_kg_m2 kg·m²
C_HB = 6  # frame_h_m m
C_MW = 7  # wheelset_mass_kg kg
C_JW = 8  # wheelset_inertia_kg_m2 kg·m²
C_RW = 9  # wheel_radius_m m
C_LC = 10  # body_half_base_m m
C_LB = 11  # bogie_half_base_m m
C_HBC1 = 12  # hbc_front_m m
C_HBC2 = 13  # hbc_rear_m m
C_HCP = 14  # coupler_h_m m
C_KPX = 15  # primary_kx_n_m N/m
C_CPX = 16  # primary_cx_n_s_m N·s/m
C_KPZ = 17  # primary_kz_n_m N/m
C_CPZ = 18  # primary_cz_n_s_m N·s/m
C_KSX = 19  # secondary_kx_n_m N/m
C_CSX = 20  # secondary_cx_n_s_m N·s/m
C_KSZ = 21  # secondary_kz_n_m N/m
C_CSZ = 22  # secondary_cz_n_s_m N·s/m
C_FPZ0 = 23  # primary_load_n N
C_FSZ0 = 24  # secondary_load_n N
C_AS_AREA = 25  # air_spring_area_m2 m²
C_BC_AREA = 26  # bc_area_m2 m²
C_BC_FRS = 27  # bc_spring_n N
C_BC_GAIN = 28  # bc_gain
C_BC_UNITS = 29  # bc_units
C_RBR = 30  # brake_radius_m m
C_E_DEAD = 31  # ebrake_dead_s s
C_E_LAG = 32  # ebrake_lag_s s
C_E_F0 = 33  # ebrake_f0_n N
C_E_P = 34  # ebrake_power_w W
C_E_VF1 = 35  # ebrake_fade_v1_m_s m/s
C_E_VF0 = 36  # ebrake_fade_v0_m_s m/s
C_REBR = 37  # ebrake_radius_m m
C_RES_SHARE = 38  # resistance_share
C_N_STATIC = 39  # axle_static_load_n N
C_MCAR = 40  # car_mass_kg kg
C_MEFF = 41  # car_mass_eff_kg kg
C_MU_N = 42  # mu_points
C_MU_V0 = 43  # mu_speed_m_s [8] m/s
C_MU0 = 51  # mu [8]
C_E_RAIL_PER_REP = 59  # ebrake_rail_per_reported
C_AERO_SHARE = 60  # aero_share
C_E_ALPHA_NOM = 61  # ebrake_alpha_nom
C_E_ND_NOM = 62  # ebrake_dead_steps
C_INV_MC = 63  # inv_body_mass 1/kg
C_INV_JC = 64  # inv_body_pitch_inertia 1/(kg·m²)
C_INV_MB = 65  # inv_frame_mass 1/kg
C_INV_JB = 66  # inv_frame_pitch_inertia 1/(kg·m²)
C_INV_MW = 67  # inv_wheelset_mass 1/kg
C_INV_JW = 68  # inv_wheelset_inertia 1/(kg·m²)
C_INV_RW = 69  # inv_wheel_radius 1/m
C_INV_ROLL = 70  # inv_roll
C_MU_SLOPE = 71  # mu_slope [8] s/m
P_CAR_STRIDE = 80
# <<< constants TRAIN_P_CAR

# >>> constants TRAIN_Y
Y_SPEED = 0  # speed_m_s m/s
Y_ACCEL = 1  # accel_m_s2 m/s²
Y_DISTANCE = 2  # distance_m m
Y_TIME = 3  # time_s s
Y_ACCEL_COM = 4  # accel_com_m_s2 m/s²
Y_BRAKE_FORCE = 5  # brake_force_n N
Y_RAIL_FORCE = 6  # rail_force_n N
Y_ADHESION_FORCE = 7  # adhesion_force_n N
Y_E_KINETIC = 8  # e_kinetic_j J
Y_E_SPRING = 9  # e_spring_j J
Y_W_SHOE = 10  # w_shoe_j J
Y_W_EBRAKE = 11  # w_ebrake_j J
Y_W_SLIDE = 12  # w_slide_j J
Y_W_DAMPER = 13  # w_damper_j J
Y_W_RESIST = 14  # w_resist_j J
Y_E_GRAVITY = 15  # e_gravity_j J
Y_STOPPED = 16  # stopped 0/1
Y_AXLE_SPEED0 = 20  # axle_speed_m_s [12] m/s
Y_AXLE_LOAD0 = 32  # axle_load_n [12] N
Y_SLIP0 = 44  # slip [12]
Y_RAIL_FORCE0 = 56  # axle_rail_force_n [12] N
Y_MU_LIMIT0 = 68  # mu_limit [12]
Y_BRAKE_TORQUE0 = 80  # brake_torque_n_m [12] N·m
Y_ETORQUE0 = 92  # etorque_n_m [12] N·m
Y_SLIDING0 = 104  # sliding [12] 0/1
Y_EBRAKE_ACHIEVED0 = 116  # ebrake_achieved_n [3] N
Y_EBRAKE_AVAILABLE0 = 119  # ebrake_available_n [3] N
Y_AIR_SPRING_P0 = 122  # air_spring_pa [3] Pa
Y_CAR_MASS0 = 125  # car_mass_kg [3] kg
Y_COUPLER_FORCE0 = 128  # coupler_force_n [2] N
Y_GEN_FORCE0 = 130  # gen_force [27] N, N·m
N_Y = 157
# <<< constants TRAIN_Y

P_LEN = P_CAR0 + N_CARS * P_CAR_STRIDE


# >>> view CAR_DOF
class CarDofView(NamedTuple):
    """Named views of ``CAR_DOF`` (:func:`car_dof_view`)."""

    body_x_m: FloatArray  # m car body x
    body_z_m: FloatArray  # m car body z
    body_pitch_rad: FloatArray  # rad car body θ
    bogie0_x_m: FloatArray  # m front bogie frame x (bogie i at D_XB + 3i)
    bogie0_z_m: FloatArray  # m front bogie frame z
    bogie0_pitch_rad: FloatArray  # rad front bogie frame θ
    bogie1_x_m: FloatArray  # m rear bogie frame x
    bogie1_z_m: FloatArray  # m rear bogie frame z
    bogie1_pitch_rad: FloatArray  # rad rear bogie frame θ


def car_dof_view(a: FloatArray, base: int, n: int) -> CarDofView:
    """Views of the CAR_DOF fields of n records at ``a[..., base + k·size]``."""
    return CarDofView(
        a[..., base + D_XC : base + n * DOF_PER_CAR : DOF_PER_CAR],
        a[..., base + D_ZC : base + n * DOF_PER_CAR : DOF_PER_CAR],
        a[..., base + D_TC : base + n * DOF_PER_CAR : DOF_PER_CAR],
        a[..., base + D_XB : base + n * DOF_PER_CAR : DOF_PER_CAR],
        a[..., base + D_ZB : base + n * DOF_PER_CAR : DOF_PER_CAR],
        a[..., base + D_TB : base + n * DOF_PER_CAR : DOF_PER_CAR],
        a[..., base + D_XB1 : base + n * DOF_PER_CAR : DOF_PER_CAR],
        a[..., base + D_ZB1 : base + n * DOF_PER_CAR : DOF_PER_CAR],
        a[..., base + D_TB1 : base + n * DOF_PER_CAR : DOF_PER_CAR],
    )


# <<< view CAR_DOF


# >>> view TRAIN_X
class TrainStateView(NamedTuple):
    """Named views of ``TRAIN_X`` (:func:`train_state_view`)."""

    body_q: FloatArray  # m, rad body coordinates, DOF_PER_CAR per car (CAR_DOF)
    body_qd: FloatArray  # m/s, rad/s their rates
    wheel_x_m: FloatArray  # m wheelset x_w
    wheel_v_m_s: FloatArray  # m/s wheelset ẋ_w
    wheel_omega_rad_s: FloatArray  # rad/s wheelset Ω (+ rolling forward)
    wheel_mode: FloatArray  # 0/1 MODE_ROLL (rail contact sticks) / MODE_SLIDE
    ebrake_force_n: FloatArray  # N achieved electric brake force of car k at the rail
    ring_pos: FloatArray  # write index of the electric-brake dead-time ring buffer
    time_s: FloatArray  # s simulated time since train_initial_state
    w_shoe_j: FloatArray  # J friction brake (shoe/pad) work at the shoe slip
    w_ebrake_j: FloatArray  # J electric brake work
    w_slide_j: FloatArray  # J wheel–rail slide dissipation (incl. re-stick impacts)
    w_damper_j: FloatArray  # J viscous damper dissipation
    w_resist_j: FloatArray  # J running-resistance work
    e_gravity_j: FloatArray  # J potential energy gained on the gradient (< 0 downhill)
    ebrake_ring_n: FloatArray  # N dead-time ring buffers, P_RING_CAP slots per car


def train_state_view(a: FloatArray) -> TrainStateView:
    """Views of the TRAIN_X fields of ``a[..., i]``: a vector or rows of them."""
    return TrainStateView(
        a[..., X_Q0 : X_Q0 + 27],
        a[..., X_QD0 : X_QD0 + 27],
        a[..., X_WX0 : X_WX0 + 12],
        a[..., X_WV0 : X_WV0 + 12],
        a[..., X_WOM0 : X_WOM0 + 12],
        a[..., X_WMODE0 : X_WMODE0 + 12],
        a[..., X_EF0 : X_EF0 + 3],
        a[..., X_RING_POS],
        a[..., X_TIME],
        a[..., X_W_SHOE],
        a[..., X_W_EBRAKE],
        a[..., X_W_SLIDE],
        a[..., X_W_DAMPER],
        a[..., X_W_RESIST],
        a[..., X_E_GRAVITY],
        a[..., X_RING0:],
    )


# <<< view TRAIN_X


# >>> view TRAIN_P
class TrainParamView(NamedTuple):
    """Named views of ``TRAIN_P`` (:func:`train_param_view`)."""

    g_cos_m_s2: FloatArray  # m/s² g·cos(α)
    g_sin_m_s2: FloatArray  # m/s² g·sin(α), α > 0 uphill
    coupler_k_n_m: FloatArray  # N/m coupler stiffness
    coupler_c_n_s_m: FloatArray  # N·s/m coupler damping
    davis_a_n: FloatArray  # N running resistance A
    davis_b_n_s_m: FloatArray  # N·s/m running resistance B
    davis_c_n_s2_m2: FloatArray  # N·s²/m² running resistance C
    adhesion_fixed: FloatArray  # fixed μ (> 0) or 0 → scaled Curtius–Kniffler
    adhesion_scale: FloatArray  # factor on μ_CK
    polach_a: FloatArray  # Polach A
    polach_b_s_m: FloatArray  # s/m Polach B
    ring_cap: FloatArray  # dead-time ring-buffer slots per car
    n_x: FloatArray  # state length
    step_nom_s: FloatArray  # s nominal step the ring buffer was sized for
    p_atm_pa: FloatArray  # Pa atmospheric pressure
    mass_total_kg: FloatArray  # kg total translating mass
    mass_eff_total_kg: FloatArray  # kg total mass + Σ J_eff/Rw²


def train_param_view(a: FloatArray) -> TrainParamView:
    """Views of the TRAIN_P fields of ``a[..., i]``: a vector or rows of them."""
    return TrainParamView(
        a[..., P_G_COS],
        a[..., P_G_SIN],
        a[..., P_K_CP],
        a[..., P_C_CP],
        a[..., P_DAVIS_A],
        a[..., P_DAVIS_B],
        a[..., P_DAVIS_C],
        a[..., P_ADH_FIXED],
        a[..., P_ADH_SCALE],
        a[..., P_POLACH_A],
        a[..., P_POLACH_B],
        a[..., P_RING_CAP],
        a[..., P_N_X],
        a[..., P_STEP_NOM],
        a[..., P_P_ATM],
        a[..., P_M_TOTAL],
        a[..., P_M_EFF_TOTAL],
    )


# <<< view TRAIN_P


# >>> view TRAIN_P_CAR
class TrainCarParamView(NamedTuple):
    """Named views of ``TRAIN_P_CAR`` (:func:`train_car_param_view`)."""

    motored: FloatArray  # 0/1 motor car
    body_mass_kg: FloatArray  # kg body mass
    body_pitch_inertia_kg_m2: FloatArray  # kg·m² body pitch inertia
    body_h_m: FloatArray  # m Hc
    frame_mass_kg: FloatArray  # kg bogie frame mass
    frame_pitch_inertia_kg_m2: FloatArray  # kg·m² frame pitch inertia
    frame_h_m: FloatArray  # m Hb
    wheelset_mass_kg: FloatArray  # kg wheelset mass
    wheelset_inertia_kg_m2: FloatArray  # kg·m² J_eff = J_w + i_g²·J_rotor
    wheel_radius_m: FloatArray  # m Rw
    body_half_base_m: FloatArray  # m Lc
    bogie_half_base_m: FloatArray  # m lb
    hbc_front_m: FloatArray  # m Hbc front bogie
    hbc_rear_m: FloatArray  # m Hbc rear bogie
    coupler_h_m: FloatArray  # m Hcp
    primary_kx_n_m: FloatArray  # N/m primary longitudinal stiffness per wheelset
    primary_cx_n_s_m: FloatArray  # N·s/m its damping
    primary_kz_n_m: FloatArray  # N/m primary vertical stiffness per wheelset
    primary_cz_n_s_m: FloatArray  # N·s/m its damping
    secondary_kx_n_m: FloatArray  # N/m secondary longitudinal per bogie: rod + air-spring shear
    secondary_cx_n_s_m: FloatArray  # N·s/m its damping
    secondary_kz_n_m: FloatArray  # N/m secondary vertical per bogie
    secondary_cz_n_s_m: FloatArray  # N·s/m its damping
    primary_load_n: FloatArray  # N static primary load per wheelset
    secondary_load_n: FloatArray  # N static secondary load per bogie
    air_spring_area_m2: FloatArray  # m² total air-spring effective area of the car
    bc_area_m2: FloatArray  # m² A_p
    bc_spring_n: FloatArray  # N F_rs
    bc_gain: FloatArray  # i_r·η_r
    bc_units: FloatArray  # n_u per wheelset
    brake_radius_m: FloatArray  # m Rbr
    ebrake_dead_s: FloatArray  # s electric brake dead time
    ebrake_lag_s: FloatArray  # s electric brake lag
    ebrake_f0_n: FloatArray  # N electric brake force limit
    ebrake_power_w: FloatArray  # W electric brake power limit
    ebrake_fade_v1_m_s: FloatArray  # m/s fade start
    ebrake_fade_v0_m_s: FloatArray  # m/s fade end
    ebrake_radius_m: FloatArray  # m electric brake radius
    resistance_share: FloatArray  # share of the train running resistance per axle of this car
    axle_static_load_n: FloatArray  # N static rail load per axle
    car_mass_kg: FloatArray  # kg car mass: body + 2 frames + 4 wheelsets
    car_mass_eff_kg: FloatArray  # kg car mass + 4·J_eff/Rw²
    mu_points: FloatArray  # number of μ_s(v) points
    mu_speed_m_s: FloatArray  # m/s speeds of the μ_s(v) table
    mu: FloatArray  # μ values (table × friction_level)
    ebrake_rail_per_reported: FloatArray  # electric rail force per unit the TCU reports
    aero_share: FloatArray  # share of the train's aerodynamic drag C·v² on this car's body
    ebrake_alpha_nom: FloatArray  # 1 − exp(−step/T_e) at the nominal step P_STEP_NOM
    ebrake_dead_steps: FloatArray  # dead time in nominal steps, at most ring capacity − 1
    inv_body_mass: FloatArray  # 1/kg 1/body mass
    inv_body_pitch_inertia: FloatArray  # 1/(kg·m²) 1/body pitch inertia
    inv_frame_mass: FloatArray  # 1/kg 1/frame mass
    inv_frame_pitch_inertia: FloatArray  # 1/(kg·m²) 1/frame pitch inertia
    inv_wheelset_mass: FloatArray  # 1/kg 1/wheelset mass
    inv_wheelset_inertia: FloatArray  # 1/(kg·m²) 1/J_eff
    inv_wheel_radius: FloatArray  # 1/m 1/Rw
    inv_roll: FloatArray  # 1/(J_eff + m_w·Rw²): F_cr = (J·F_e + m·Rw·T)·this
    mu_slope: FloatArray  # s/m slope of the μ_s(v) segment ending at point i (slot 0 and beyond the table: 0)


def train_car_param_view(a: FloatArray) -> TrainCarParamView:
    """Views of the TRAIN_P_CAR fields of ``a[..., i]``: a vector or rows of them."""
    return TrainCarParamView(
        a[..., C_MOTORED],
        a[..., C_MC],
        a[..., C_JC],
        a[..., C_HC],
        a[..., C_MB],
        a[..., C_JB],
        a[..., C_HB],
        a[..., C_MW],
        a[..., C_JW],
        a[..., C_RW],
        a[..., C_LC],
        a[..., C_LB],
        a[..., C_HBC1],
        a[..., C_HBC2],
        a[..., C_HCP],
        a[..., C_KPX],
        a[..., C_CPX],
        a[..., C_KPZ],
        a[..., C_CPZ],
        a[..., C_KSX],
        a[..., C_CSX],
        a[..., C_KSZ],
        a[..., C_CSZ],
        a[..., C_FPZ0],
        a[..., C_FSZ0],
        a[..., C_AS_AREA],
        a[..., C_BC_AREA],
        a[..., C_BC_FRS],
        a[..., C_BC_GAIN],
        a[..., C_BC_UNITS],
        a[..., C_RBR],
        a[..., C_E_DEAD],
        a[..., C_E_LAG],
        a[..., C_E_F0],
        a[..., C_E_P],
        a[..., C_E_VF1],
        a[..., C_E_VF0],
        a[..., C_REBR],
        a[..., C_RES_SHARE],
        a[..., C_N_STATIC],
        a[..., C_MCAR],
        a[..., C_MEFF],
        a[..., C_MU_N],
        a[..., C_MU_V0 : C_MU_V0 + 8],
        a[..., C_MU0 : C_MU0 + 8],
        a[..., C_E_RAIL_PER_REP],
        a[..., C_AERO_SHARE],
        a[..., C_E_ALPHA_NOM],
        a[..., C_E_ND_NOM],
        a[..., C_INV_MC],
        a[..., C_INV_JC],
        a[..., C_INV_MB],
        a[..., C_INV_JB],
        a[..., C_INV_MW],
        a[..., C_INV_JW],
        a[..., C_INV_RW],
        a[..., C_INV_ROLL],
        a[..., C_MU_SLOPE : C_MU_SLOPE + 8],
    )


# <<< view TRAIN_P_CAR


# >>> view TRAIN_Y
class TrainOutputView(NamedTuple):
    """Named views of ``TRAIN_Y`` (:func:`train_output_view`)."""

    speed_m_s: FloatArray  # m/s lead car body speed
    accel_m_s2: FloatArray  # m/s² lead car body acceleration over the step (+ forward)
    distance_m: FloatArray  # m lead car body position
    time_s: FloatArray  # s simulated time
    accel_com_m_s2: FloatArray  # m/s² acceleration of the train's centre of mass
    brake_force_n: FloatArray  # N total retarding brake force Σ(T_p + T_e)/Rw
    rail_force_n: FloatArray  # N Σ F_r (+ retarding)
    adhesion_force_n: FloatArray  # N Σ μ_max·N
    e_kinetic_j: FloatArray  # J kinetic energy incl. rotating masses (on entry)
    e_spring_j: FloatArray  # J elastic energy of all springs (on entry)
    w_shoe_j: FloatArray  # J X_W_SHOE on entry
    w_ebrake_j: FloatArray  # J X_W_EBRAKE on entry
    w_slide_j: FloatArray  # J X_W_SLIDE on entry
    w_damper_j: FloatArray  # J X_W_DAMPER on entry
    w_resist_j: FloatArray  # J X_W_RESIST on entry
    e_gravity_j: FloatArray  # J X_E_GRAVITY on entry
    stopped: FloatArray  # 0/1 1.0 when every wheelset is at rest (ẋ_w = Ω = 0)
    axle_speed_m_s: FloatArray  # m/s Ω·Rw
    axle_load_n: FloatArray  # N rail normal force N
    slip: FloatArray  # (ẋ_w − ΩRw)/ẋ_w
    axle_rail_force_n: FloatArray  # N F_r (+ retarding)
    mu_limit: FloatArray  # μ_max at the axle
    brake_torque_n_m: FloatArray  # N·m applied friction-brake torque
    etorque_n_m: FloatArray  # N·m applied electric torque
    sliding: FloatArray  # 0/1 1.0 while the axle slides
    ebrake_achieved_n: FloatArray  # N achieved electric brake force per car
    ebrake_available_n: FloatArray  # N available electric brake force per car
    air_spring_pa: FloatArray  # Pa air-spring pressure, absolute (load-weighing signal)
    car_mass_kg: FloatArray  # kg car mass
    coupler_force_n: FloatArray  # N coupler force (tension > 0)
    gen_force: FloatArray  # N, N·m generalized forces on the 27 body DOF


def train_output_view(a: FloatArray) -> TrainOutputView:
    """Views of the TRAIN_Y fields of ``a[..., i]``: a vector or rows of them."""
    return TrainOutputView(
        a[..., Y_SPEED],
        a[..., Y_ACCEL],
        a[..., Y_DISTANCE],
        a[..., Y_TIME],
        a[..., Y_ACCEL_COM],
        a[..., Y_BRAKE_FORCE],
        a[..., Y_RAIL_FORCE],
        a[..., Y_ADHESION_FORCE],
        a[..., Y_E_KINETIC],
        a[..., Y_E_SPRING],
        a[..., Y_W_SHOE],
        a[..., Y_W_EBRAKE],
        a[..., Y_W_SLIDE],
        a[..., Y_W_DAMPER],
        a[..., Y_W_RESIST],
        a[..., Y_E_GRAVITY],
        a[..., Y_STOPPED],
        a[..., Y_AXLE_SPEED0 : Y_AXLE_SPEED0 + 12],
        a[..., Y_AXLE_LOAD0 : Y_AXLE_LOAD0 + 12],
        a[..., Y_SLIP0 : Y_SLIP0 + 12],
        a[..., Y_RAIL_FORCE0 : Y_RAIL_FORCE0 + 12],
        a[..., Y_MU_LIMIT0 : Y_MU_LIMIT0 + 12],
        a[..., Y_BRAKE_TORQUE0 : Y_BRAKE_TORQUE0 + 12],
        a[..., Y_ETORQUE0 : Y_ETORQUE0 + 12],
        a[..., Y_SLIDING0 : Y_SLIDING0 + 12],
        a[..., Y_EBRAKE_ACHIEVED0 : Y_EBRAKE_ACHIEVED0 + 3],
        a[..., Y_EBRAKE_AVAILABLE0 : Y_EBRAKE_AVAILABLE0 + 3],
        a[..., Y_AIR_SPRING_P0 : Y_AIR_SPRING_P0 + 3],
        a[..., Y_CAR_MASS0 : Y_CAR_MASS0 + 3],
        a[..., Y_COUPLER_FORCE0 : Y_COUPLER_FORCE0 + 2],
        a[..., Y_GEN_FORCE0 : Y_GEN_FORCE0 + 27],
    )


# <<< view TRAIN_Y
