"""Unit conversions at the JSBSim boundary (JSBSim's properties are English units)."""

import math

FT_TO_M = 0.3048
M_TO_FT = 1.0 / FT_TO_M
LBF_TO_N = 4.4482216152605
N_TO_LBF = 1.0 / LBF_TO_N
LBFFT_TO_NM = LBF_TO_N * FT_TO_M
SLUGFT3_TO_KGM3 = 515.3788183931961
SLUG_TO_KG = 14.593902937206364
KG_TO_LB = 1.0 / 0.45359237  # pounds of weight per kg of mass (JSBSim's point-mass weights)
M_TO_IN = 1.0 / 0.0254
DEG = math.pi / 180.0
RAD_TO_DEG = 180.0 / math.pi
R2D = RAD_TO_DEG  # the short name used in formulas
