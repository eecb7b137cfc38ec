"""The slots of the native kernels' tables (:mod:`.kernels`): the layout array of
:func:`.capi.offsets_array` (``O_*``, ``OC_*``, ``OW_*``, ``F_*``), a robot's row of
addresses (``T_*``), its integers (``N_*``) and numbers (``S_*``), and the model's sizes
(``D_*``)."""

# ----- the layout array (capi.offsets_array) ---------------------------------------------------
(O_TIME, O_QPOS, O_QVEL, O_CTRL, O_XMAT, O_QFRC_BIAS, O_QFRC_PASSIVE, O_ACTUATOR_FORCE) = range(8)
(O_EFC_J, O_EFC_AREF, O_EFC_VEL, O_EFC_FORCE, O_EFC_POS, O_CONTACT) = range(8, 14)
(O_NCON, O_NEFC, O_NE, O_WARNING) = range(14, 18)
(OC_GEOM, OC_EFC_ADDRESS, OC_DIM, OC_FRAME, OC_FRICTION, OC_SIZE) = range(18, 24)
(OW_SIZE, OW_NUMBER, F_STEP1, F_STEP2, F_FULLM) = range(24, 29)
O_LEN = 29
# ----- a robot's row of addresses (T) --------------------------------------------------------
(T_M, T_D, T_IP, T_FP, T_G, T_GDZ, T_R, T_MM, T_Q, T_Z, T_QS, T_BS, T_CD, T_TMP) = range(14)
(T_RHS, T_TAU, T_ZR, T_ZRD, T_B, T_ACT, T_MOTORS, T_LAW, T_PP, T_PA, T_MASK) = range(14, 25)
(T_PART, T_STATE, T_ROWS, T_KEY, T_PKEY, T_PREVJ, T_ACC, T_UNSTABLE) = range(25, 33)
T_LEN = 33
# ----- a robot's integers (N) and numbers (S) ------------------------------------------------
N_COMPENSATE, N_CHASSIS, N_ELLIPTIC, N_UNSTABLE0, N_PP, N_PA, N_PLATFORM, N_NUNSTABLE = range(8)
N_LEN = 8
S_KM, S_INV_H = range(2)
S_LEN = 2
# ----- the model's sizes (shared by a batch) -------------------------------------------------
D_NQ, D_NV, D_NU, D_NBODY, D_NGEOM, D_KA, D_CAP, D_NWARN = range(8)
D_LEN = 8
