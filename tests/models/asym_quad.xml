<!-- Test model (ours): an asymmetric four-rotor in the style of a camera drone — rotors on a 0.28 m x 0.36 m
     rectangle at two heights, thrusters at sites (motor, gear "0 0 1 0 0 +/-kappa" with the diagonal pairs'
     yaw signs alike), a centre of mass 0.050 m above and 0.012 m ahead of the body origin, an inertia with
     products, no thrust lag, no disturbance actuators, Euler at 10 ms, air (density, viscosity).  The rotor
     geoms and sites sit in a welded child body.  Masses: 0.8 kg at (0.02 0 0.04) plus four 0.125 kg rotors
     (mean height 0.065 m): CoM = (0.016, 0, 0.0645) / 1.3 m (tests/test_multirotor.py). -->
<mujoco model="asym_quad">
  <compiler autolimits="true"/>
  <option timestep="0.01" density="1.225" viscosity="1.8e-5"/>
  <default>
    <geom contype="0" conaffinity="0"/>
    <motor ctrlrange="0 13"/>
  </default>
  <worldbody>
    <body name="drone" pos="0 0 1">
      <freejoint/>
      <inertial pos="0.02 0 0.04" mass="0.8" fullinertia="0.010 0.016 0.024 0.0006 -0.0009 0.0004"/>
      <geom type="box" size=".1 .05 .03" pos="0 0 .04" mass="0"/>
      <body name="rotors">
        <geom name="rotor1" type="ellipsoid" size=".1 .1 .01" pos="-.14 -.18 .05" mass=".125"/>
        <geom name="rotor2" type="ellipsoid" size=".1 .1 .01" pos="-.14 .18 .05" mass=".125"/>
        <geom name="rotor3" type="ellipsoid" size=".1 .1 .01" pos=".14 .18 .08" mass=".125"/>
        <geom name="rotor4" type="ellipsoid" size=".1 .1 .01" pos=".14 -.18 .08" mass=".125"/>
        <site name="thrust1" pos="-.14 -.18 .05"/>
        <site name="thrust2" pos="-.14 .18 .05"/>
        <site name="thrust3" pos=".14 .18 .08"/>
        <site name="thrust4" pos=".14 -.18 .08"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="thrust1" site="thrust1" gear="0 0 1 0 0 -.0201"/>
    <motor name="thrust2" site="thrust2" gear="0 0 1 0 0 .0201"/>
    <motor name="thrust3" site="thrust3" gear="0 0 1 0 0 -.0201"/>
    <motor name="thrust4" site="thrust4" gear="0 0 1 0 0 .0201"/>
  </actuator>
</mujoco>
