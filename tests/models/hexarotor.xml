<!-- Test model (ours): a six-rotor on a hexagon of radius 0.25 m (rotor k at angle 60 k degrees), alternate
     rotors spinning the other way (yaw gear +/-0.015), each thrust through a 20 ms first-order lag
     (dyntype filter), the rotor sites in a child body rotated 30 degrees about z (the frames compose), RK4
     at 1 ms.  Mass 1.2 kg, diagonal inertia. -->
<mujoco model="hexarotor">
  <compiler autolimits="true" inertiafromgeom="false"/>
  <option timestep="0.001" integrator="RK4"/>
  <default>
    <general dyntype="filter" dynprm="0.02" gaintype="fixed" gainprm="1" biastype="none" ctrlrange="0 8"/>
  </default>
  <worldbody>
    <body name="hexa" pos="0 0 1">
      <freejoint/>
      <inertial pos="0 0 0" mass="1.2" diaginertia="0.02 0.02 0.035"/>
      <geom type="cylinder" size=".08 .02" contype="0" conaffinity="0"/>
      <body name="arms" euler="0 0 30">
        <site name="r1" pos="0.2165064 -0.125 0"/>
        <site name="r2" pos="0.2165064 0.125 0"/>
        <site name="r3" pos="0 0.25 0"/>
        <site name="r4" pos="-0.2165064 0.125 0"/>
        <site name="r5" pos="-0.2165064 -0.125 0"/>
        <site name="r6" pos="0 -0.25 0"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <general name="r1" site="r1" gear="0 0 1 0 0 -0.015"/>
    <general name="r2" site="r2" gear="0 0 1 0 0 0.015"/>
    <general name="r3" site="r3" gear="0 0 1 0 0 -0.015"/>
    <general name="r4" site="r4" gear="0 0 1 0 0 0.015"/>
    <general name="r5" site="r5" gear="0 0 1 0 0 -0.015"/>
    <general name="r6" site="r6" gear="0 0 1 0 0 0.015"/>
  </actuator>
</mujoco>
