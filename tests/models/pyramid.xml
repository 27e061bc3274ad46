<!--
  A four-wheel pyramid spacecraft written for mjatt's tests (not a model of any real spacecraft).

  Four identical reaction wheels on the standard pyramid: wheel i spins about
      a_i = (±cos45° sin β, ±cos45° sin β, cos β) with cos β = 1/sqrt(3)  (β = 54.7356°),
  i.e. a_i = (±1, ±1, 1)/sqrt(3), one wheel per quadrant.  Each wheel body is rotated so that its own z
  axis is the wheel axis (zaxis="±1 ±1 1") and its joint says axis="0 0 1": only by composing the body frame
  does the axis read (0.577, 0.577, 0.577) in the bus frame.  Then A Aᵀ = (4/3) I, so the minimum-norm
  allocation is A⁺ = (3/4) Aᵀ.

  Wheels: discs, I_s = 0.7259e-4 kg m² (spin, local z), I_t = I_s / 2 (the thesis's wheel), lag 0.1 s,
  ±1 N m.  Bus: diag(60, 60, 90) kg m² less the wheels' transverse share Σ I_t (I − a aᵀ) = (8/3) I_t I,
  so J = diag(60, 60, 90) kg m² (about the bus origin = every centre of mass).
  No disturbance actuators: disturbances enter as a generalised force on the bus.
-->
<mujoco model="pyramid">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 0">
    <flag contact="disable"/>
  </option>
  <default>
    <geom contype="0" conaffinity="0"/>
    <default class="wheel">
      <joint type="hinge" axis="0 0 1" damping="0" armature="0" frictionloss="0"/>
      <geom type="cylinder" size="0.05 0.01" pos="0 0 0.5"/>
      <general dyntype="filter" dynprm="0.1" gaintype="fixed" gainprm="1" biastype="none" ctrlrange="-1 1"/>
    </default>
  </default>
  <worldbody>
    <body name="bus">
      <freejoint/>
      <inertial pos="0 0 0" mass="150" diaginertia="59.99990321333333 59.99990321333333 89.99990321333334"/>
      <geom type="box" size="0.5 0.5 0.4"/>
      <body name="rw1" zaxis="1 1 1">
        <inertial pos="0 0 0" mass="0.058" diaginertia="3.6295e-5 3.6295e-5 0.7259e-4"/>
        <joint name="rw1" class="wheel"/>
        <geom class="wheel"/>
      </body>
      <body name="rw2" zaxis="-1 1 1">
        <inertial pos="0 0 0" mass="0.058" diaginertia="3.6295e-5 3.6295e-5 0.7259e-4"/>
        <joint name="rw2" class="wheel"/>
        <geom class="wheel"/>
      </body>
      <body name="rw3" zaxis="-1 -1 1">
        <inertial pos="0 0 0" mass="0.058" diaginertia="3.6295e-5 3.6295e-5 0.7259e-4"/>
        <joint name="rw3" class="wheel"/>
        <geom class="wheel"/>
      </body>
      <body name="rw4" zaxis="1 -1 1">
        <inertial pos="0 0 0" mass="0.058" diaginertia="3.6295e-5 3.6295e-5 0.7259e-4"/>
        <joint name="rw4" class="wheel"/>
        <geom class="wheel"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <general name="rw1" class="wheel" joint="rw1"/>
    <general name="rw2" class="wheel" joint="rw2"/>
    <general name="rw3" class="wheel" joint="rw3"/>
    <general name="rw4" class="wheel" joint="rw4"/>
  </actuator>
</mujoco>
