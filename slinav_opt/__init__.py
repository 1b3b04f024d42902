"""slinav_opt: orbit determination with onboard accelerometers.

Batch (multiple-shooting, IPOPT) and sequential (CKF + RTS smoother)
estimators built on one set of CasADi force and measurement models, for the
OSIRIS-REx at Bennu study of Rybak et al. (Adv. Space Res. 71, 2023).
"""

__version__ = "0.1.0"
