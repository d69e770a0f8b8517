"""Index constants of the train model's flat arrays: state ``x``, parameters ``p``, outputs ``y``.

Module-level ints are compile-time constants inside numba kernels.  Numbering (CONTRACTS.md):
car k = 0..2, bogie b = 0..5 (car b//2), axle a = 0..11 (bogie a//2), front to rear.

State ``x`` (length ``int(p[P_N_X])``)::

    X_Q0 + 9k + d     body coordinates of car k: d = D_XC, D_ZC, D_TC (car body x, z, θ),
                      D_XB + 3i, D_ZB + 3i, D_TB + 3i (bogie i = 0 front, 1 rear); m, rad
                      (z, θ from static equilibrium; x from the start position)
    X_QD0 + ...       their rates (m/s, rad/s)
    X_WX0 + a         wheelset x_w (m), X_WV0 + a: ẋ_w (m/s), X_WOM0 + a: Ω (rad/s, + rolling forward)
    X_WMODE0 + a      0 = rolling (rail contact sticks), 1 = sliding
    X_EF0 + k         achieved electric brake force of car k at the rail (N)
    X_RING_POS        write index of the electric-brake dead-time ring buffer
    X_TIME            simulated time since train_initial_state (s)
    X_W_*             energy accumulators (J, energy removed from the mechanics, ≥ 0 except gravity)
    X_RING0 + k·cap + i   dead-time ring buffer of car k (cap = int(p[P_RING_CAP]))
"""

from __future__ import annotations

N_CARS = 3
N_BOGIES = 6
N_AXLES = 12
N_BODY_DOF = 27
DOF_PER_CAR = 9

# --- body coordinates within a car block
D_XC = 0
D_ZC = 1
D_TC = 2
D_XB = 3  # + 3*i
D_ZB = 4
D_TB = 5

# --- state x
X_Q0 = 0
X_QD0 = X_Q0 + N_BODY_DOF
X_WX0 = X_QD0 + N_BODY_DOF
X_WV0 = X_WX0 + N_AXLES
X_WOM0 = X_WV0 + N_AXLES
X_WMODE0 = X_WOM0 + N_AXLES
X_EF0 = X_WMODE0 + N_AXLES
X_RING_POS = X_EF0 + N_CARS
X_TIME = X_RING_POS + 1
X_W_SHOE = X_TIME + 1  # friction brake (shoe/pad) work at the shoe slip
X_W_EBRAKE = X_W_SHOE + 1  # electric brake work
X_W_SLIDE = X_W_EBRAKE + 1  # wheel–rail slide dissipation (incl. re-stick impacts)
X_W_DAMPER = X_W_SLIDE + 1  # viscous damper dissipation
X_W_RESIST = X_W_DAMPER + 1  # running-resistance work
X_E_GRAVITY = X_W_RESIST + 1  # potential energy gained on the gradient (< 0 downhill)
X_RING0 = X_E_GRAVITY + 1

MODE_ROLL = 0.0
MODE_SLIDE = 1.0

# --- parameters p: global block
P_G_COS = 0  # g·cos(α) (m/s²)
P_G_SIN = 1  # g·sin(α), α > 0 uphill (m/s²)
P_K_CP = 2  # coupler stiffness (N/m)
P_C_CP = 3  # coupler damping (N·s/m)
P_DAVIS_A = 4  # N
P_DAVIS_B = 5  # N·s/m
P_DAVIS_C = 6  # N·s²/m²
P_ADH_FIXED = 7  # fixed μ (> 0) or 0 → scaled Curtius–Kniffler
P_ADH_SCALE = 8  # factor on μ_CK
P_POLACH_A = 9
P_POLACH_B = 10  # s/m
P_RING_CAP = 11  # dead-time ring-buffer slots per car
P_N_X = 12  # state length
P_STEP_NOM = 13  # nominal step the ring buffer was sized for (s)
P_P_ATM = 14  # Pa
P_M_TOTAL = 15  # total translating mass (kg)
P_M_EFF_TOTAL = 16  # total mass + Σ J_eff/Rw² (kg)
P_CAR0 = 20
P_CAR_STRIDE = 72

# --- parameters p: per-car block at P_CAR0 + k*P_CAR_STRIDE (per-element values already summed)
C_MOTORED = 0
C_MC = 1  # body mass (kg)
C_JC = 2  # body pitch inertia (kg·m²)
C_HC = 3  # Hc (m)
C_MB = 4  # bogie frame mass (kg)
C_JB = 5  # frame pitch inertia (kg·m²)
C_HB = 6  # Hb (m)
C_MW = 7  # wheelset mass (kg)
C_JW = 8  # J_eff = J_w + i_g²·J_rotor (kg·m²)
C_RW = 9  # Rw (m)
C_LC = 10  # Lc (m)
C_LB = 11  # lb (m)
C_HBC1 = 12  # Hbc front bogie (m)
C_HBC2 = 13  # Hbc rear bogie (m)
C_HCP = 14  # Hcp (m)
C_KPX = 15  # primary longitudinal stiffness per wheelset (N/m)
C_CPX = 16
C_KPZ = 17  # primary vertical stiffness per wheelset (N/m)
C_CPZ = 18
C_KSX = 19  # secondary longitudinal per bogie: rod + air-spring shear (N/m)
C_CSX = 20
C_KSZ = 21  # secondary vertical per bogie (N/m)
C_CSZ = 22
C_FPZ0 = 23  # static primary load per wheelset (N)
C_FSZ0 = 24  # static secondary load per bogie (N)
C_AS_AREA = 25  # total air-spring effective area of the car (m²)
C_BC_AREA = 26  # A_p (m²)
C_BC_FRS = 27  # F_rs (N)
C_BC_GAIN = 28  # i_r·η_r
C_BC_UNITS = 29  # n_u per wheelset
C_RBR = 30  # Rbr (m)
C_E_DEAD = 31  # s
C_E_LAG = 32  # s
C_E_F0 = 33  # N
C_E_P = 34  # W
C_E_VF1 = 35  # m/s
C_E_VF0 = 36  # m/s
C_REBR = 37  # m
C_RES_SHARE = 38  # share of the train running resistance per axle of this car
C_N_STATIC = 39  # static rail load per axle (N)
C_MCAR = 40  # car mass: body + 2 frames + 4 wheelsets (kg)
C_MEFF = 41  # car mass + 4·J_eff/Rw² (kg)
C_MU_N = 42  # number of μ_s(v) points
C_MU_V0 = 43  # speeds (m/s), MAX_MU_POINTS slots
C_MU0 = 51  # μ values (table × friction_level), MAX_MU_POINTS slots
C_E_RAIL_PER_REP = 59  # electric rail force per unit of the force the TCU reports (achieved/reported)
C_AERO_SHARE = 60  # share of the train's aerodynamic drag C·v² on this car's body
# derived at pack time (the step kernel multiplies instead of dividing; same quantities)
C_E_ALPHA_NOM = 61  # 1 − exp(−step/T_e) of the electric actuator at the nominal step P_STEP_NOM
C_E_ND_NOM = 62  # dead time in nominal steps, round(τ_d/step), at most ring capacity − 1
C_INV_MC = 63  # 1/body mass (1/kg)
C_INV_JC = 64  # 1/body pitch inertia
C_INV_MB = 65  # 1/frame mass
C_INV_JB = 66  # 1/frame pitch inertia
C_INV_MW = 67  # 1/wheelset mass
C_INV_JW = 68  # 1/J_eff
C_INV_RW = 69  # 1/Rw (1/m)
C_INV_ROLL = 70  # 1/(J_eff + m_w·Rw²): the rolling wheelset's critical force F_cr = (J·F_e + m·Rw·T)·this
P_LEN = P_CAR0 + N_CARS * P_CAR_STRIDE

# --- outputs y
Y_SPEED = 0  # lead car body speed (m/s)
Y_ACCEL = 1  # lead car body acceleration over the step (m/s², + forward)
Y_DISTANCE = 2  # lead car body position (m)
Y_TIME = 3  # s
Y_ACCEL_COM = 4  # acceleration of the train's centre of mass (m/s²)
Y_BRAKE_FORCE = 5  # total retarding brake force Σ(T_p + T_e)/Rw (N)
Y_RAIL_FORCE = 6  # Σ F_r (N, + retarding)
Y_ADHESION_FORCE = 7  # Σ μ_max·N (N)
Y_E_KINETIC = 8  # kinetic energy incl. rotating masses (J)   ┐ evaluated on entry
Y_E_SPRING = 9  # elastic energy of all springs (J)            │ (time Y_TIME − dt), a
Y_W_SHOE = 10  #                                               │ consistent snapshot for
Y_W_EBRAKE = 11  #                                             │ the energy balance
Y_W_SLIDE = 12  #                                              │
Y_W_DAMPER = 13  #                                             │
Y_W_RESIST = 14  #                                             │
Y_E_GRAVITY = 15  #                                            ┘
Y_STOPPED = 16  # 1.0 when every wheelset is at rest (ẋ_w = Ω = 0)
Y_AXLE_SPEED0 = 20  # Ω·Rw (m/s), 12
Y_AXLE_LOAD0 = Y_AXLE_SPEED0 + N_AXLES  # rail normal force N (N), 12
Y_SLIP0 = Y_AXLE_LOAD0 + N_AXLES  # (ẋ_w − ΩRw)/ẋ_w, 12
Y_RAIL_FORCE0 = Y_SLIP0 + N_AXLES  # F_r (N, + retarding), 12
Y_MU_LIMIT0 = Y_RAIL_FORCE0 + N_AXLES  # μ_max at the axle (1), 12
Y_BRAKE_TORQUE0 = Y_MU_LIMIT0 + N_AXLES  # applied friction-brake torque (N·m), 12
Y_ETORQUE0 = Y_BRAKE_TORQUE0 + N_AXLES  # applied electric torque (N·m), 12
Y_SLIDING0 = Y_ETORQUE0 + N_AXLES  # 1.0 while the axle slides, 12
Y_EBRAKE_ACHIEVED0 = Y_SLIDING0 + N_AXLES  # N, 3
Y_EBRAKE_AVAILABLE0 = Y_EBRAKE_ACHIEVED0 + N_CARS  # N, 3
Y_AIR_SPRING_P0 = Y_EBRAKE_AVAILABLE0 + N_CARS  # Pa abs, 3 (load-weighing signal)
Y_CAR_MASS0 = Y_AIR_SPRING_P0 + N_CARS  # kg, 3
Y_COUPLER_FORCE0 = Y_CAR_MASS0 + N_CARS  # N (tension > 0), 2
Y_GEN_FORCE0 = Y_COUPLER_FORCE0 + N_CARS - 1  # generalized forces on the 27 body DOF (N, N·m)
N_Y = Y_GEN_FORCE0 + N_BODY_DOF
