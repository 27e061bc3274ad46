"""Paper 001 — "Trajectory Tracking Control Performance Analysis of a Quadrotor in the Presence of External
Disturbances", Crazyflie 2.0: the PD, SMC and LQR position/attitude laws over the paper's square,
noisy-square, hover and step cases, the published LQR gain reproduced, MuJoCo against the analytic model.
"""

from mjatt.studies.descriptor import StudyInfo

STUDY = StudyInfo(
    name="crazyflie", paper="001",
    title="Crazyflie quadrotor: PD, SMC and LQR",
    module="mjatt.studies.crazyflie001.study",
    run_function="compare_crazyflie", format_function="format_compare_crazyflie")
