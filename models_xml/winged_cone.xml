<!--
  NASA Langley generic winged-cone (empty configuration) of paper 004 ("Attitude tracking control of
  hypersonic vehicle based on an improved prescribed performance dynamic surface control"), Table 1.

  Units: SI (m, kg, s, N, N m, rad).  Quaternions scalar-first (w, x, y, z).
  World: x north (the initial flight direction), y west, z up; the altitude H is world z.
  Body frame (FLU): x forward through the nose, y out of the LEFT wing, z up; the body origin is the
  centre of mass.  The paper's aerospace axes (FRD: x forward, y right, z down) are diag(1, -1, -1) of
  these; mjatt/vehicles/winged_cone/aero.py is the one place for the frames and signs (p = w_x, q = -w_y, r = -w_z).

  Mass and inertia (Table 1): m0 = 63 500 kg, J_x = 637 234, J_y = J_z = 6 101 181 kg m^2 (principal
  about the body axes; diag(1, -1, -1) leaves a diagonal tensor unchanged).  inertiafromgeom="false":
  the geoms below are drawing only (primitives, so the Rerun 3-D view shows them), no mass, no contacts.

  Aerodynamics: NOT in MuJoCo.  mjatt/vehicles/winged_cone/compiled.py (numba; callback.py is the Python
  reference) computes the polynomial aerodynamics at every RK4 stage in mjcb_passive (installed per run
  by the adapter's session) and adds the wrench to qfrc_passive (as mj_applyFT would).  The force acts
  at the site "aero_centre", x_cg = 4.467 m AHEAD of the CoM: r x F = (x_cg, 0, 0) x F gives the pitch
  transfer term +x_cg (D sin(alpha) + L cos(alpha)) of eq 1 exactly (destabilising, as eq 1 has it), and +x_cg F_y in yaw (eq 1 prints -x_cg Y; no single point
  gives both - see aero.py, transfer = "site" | "eq1" | "none").

  Gravity: opt.gravity = 0; the callback applies m0 g(H) at the CoM along -z_world with
  g(H) = g0 (R_e / (R_e + H))^2 (Table 1), re-evaluated at every stage (flat, non-rotating Earth, as eq 1).
  Atmosphere: rho = rho0 exp(-H / H0); MuJoCo's own fluid model is off (density = viscosity = 0).

  Control surfaces elevon_left (delta_e), elevon_right (delta_a), rudder (delta_r): position-like states.
  Each is a <general> actuator with dyntype="filter": ctrl = commanded deflection [rad], the activation
  act = the actual deflection [rad] through a first-order lag tau_a = 0.02 s (ours: the source platform
  gives a rate limit and a range, no bandwidth).  gainprm = 0 and biastype none: they apply no force;
  the aero callback reads the deflections from data.act.  Positive deflection = trailing edge up.
    * range: ctrlrange = actrange = +-20 deg = +-0.3490659 rad (ctrllimited switched by the scenario's
      saturation flag; actlimited as a backstop).
    * rate limit 10 rad/s: the adapter's limit() clips the command to act +- 10 rad/s * tau_a as well as
      to +-20 deg.  For a command held over a step the filter rate (ctrl - act)/tau_a then starts at most
      10 rad/s and only decays, so |d delta / dt| <= 10 rad/s holds inside every step.  Both clips are
      logged (surface_cmd vs surface_demand, and the sat_range / sat_rate telemetry).
    * dyntype="filter", not "filterexact": under RK4, MuJoCo 4.0.1 integrates "filter" activations with
      RK4 (4th order); "filterexact" is only first-order accurate there.

  Options: RK4, timestep 1 ms = tau_a / 20 (the lag is the fastest dynamics of the plant: the airframe's
  pitch divergence is <= 4.3 1/s, the roll mode slower; the NDO (60 rad/s) and the DSC filter (tau = 5 ms)
  live in the sampled controller, not in the plant).  With a lag within ~10 timesteps MuJoCo's RK4
  converges only to first order in dt; tau_a / dt = 20 keeps that
  below the cross-check tolerances.
-->
<mujoco model="winged_cone">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>

  <option timestep="0.001" integrator="RK4" gravity="0 0 0" density="0" viscosity="0">
    <flag contact="disable"/>
  </option>

  <default>
    <geom contype="0" conaffinity="0" group="1"/>
    <site group="3"/>
    <default class="hull">
      <geom rgba="0.78 0.8 0.84 1"/>
    </default>
    <default class="wing">
      <geom type="box" rgba="0.62 0.65 0.7 1"/>
    </default>
    <default class="surface_geom">
      <geom type="box" rgba="0.85 0.35 0.2 1"/>
    </default>
    <default class="surface">
      <!-- ctrl = commanded deflection [rad]; act = actual deflection (lag tau_a = 0.02 s); no force -->
      <general dyntype="filter" dynprm="0.02" gaintype="fixed" gainprm="0" biastype="none"
               ctrlrange="-0.3490658503988659 0.3490658503988659" ctrllimited="true"
               actrange="-0.3490658503988659 0.3490658503988659" actlimited="true"/>
    </default>
  </default>

  <worldbody>
    <body name="winged_cone" pos="0 0 33000">
      <freejoint name="root"/>
      <inertial pos="0 0 0" mass="63500" diaginertia="637234 6101181 6101181"/>
      <!-- the point where the aerodynamic force acts: x_cg ahead of the CoM (Table 1) -->
      <site name="aero_centre" pos="4.467 0 0" size="0.5" rgba="1 0.2 0.2 1"/>
      <site name="cg" pos="0 0 0" size="0.5" rgba="0.2 0.2 1 1"/>
      <!-- 5 deg half-angle cone forebody (stepped), cylindrical aft body -->
      <geom name="cone1" type="cylinder" fromto="36.00 0 0 28.33 0 0" size="0.335" class="hull"/>
      <geom name="cone2" type="cylinder" fromto="28.33 0 0 20.67 0 0" size="1.006" class="hull"/>
      <geom name="cone3" type="cylinder" fromto="20.67 0 0 13.00 0 0" size="1.677" class="hull"/>
      <geom name="cone4" type="cylinder" fromto="13.00 0 0 5.33 0 0" size="2.348" class="hull"/>
      <geom name="cone5" type="cylinder" fromto="5.33 0 0 -2.33 0 0" size="3.018" class="hull"/>
      <geom name="cone6" type="cylinder" fromto="-2.33 0 0 -10.00 0 0" size="3.689" class="hull"/>
      <geom name="aftbody" type="cylinder" fromto="-10.00 0 0 -22.00 0 0" size="4.02" class="hull"/>
      <!-- delta wings (span b = 18.29 m), three chordwise-shortening strips each; y > 0 is the left wing -->
      <geom name="wing_left1" class="wing" pos="-14.0 5.0 -1.0" size="7.5 1.0 0.15"/>
      <geom name="wing_left2" class="wing" pos="-16.5 7.0 -1.0" size="5.0 1.0 0.12"/>
      <geom name="wing_left3" class="wing" pos="-18.5 8.6 -1.0" size="3.0 0.6 0.1"/>
      <geom name="wing_right1" class="wing" pos="-14.0 -5.0 -1.0" size="7.5 1.0 0.15"/>
      <geom name="wing_right2" class="wing" pos="-16.5 -7.0 -1.0" size="5.0 1.0 0.12"/>
      <geom name="wing_right3" class="wing" pos="-18.5 -8.6 -1.0" size="3.0 0.6 0.1"/>
      <!-- vertical tail with the rudder -->
      <geom name="fin1" class="wing" pos="-17.0 0 5.0" size="4.5 0.12 1.0"/>
      <geom name="fin2" class="wing" pos="-18.5 0 7.0" size="3.0 0.1 1.0"/>
      <geom name="rudder_geom" class="surface_geom" pos="-22.8 0 5.5" size="0.8 0.1 2.0"/>
      <!-- elevons at the wing trailing edges (drawn undeflected) -->
      <geom name="elevon_left_geom" class="surface_geom" pos="-22.3 6.5 -1.0" size="0.8 2.2 0.1"/>
      <geom name="elevon_right_geom" class="surface_geom" pos="-22.3 -6.5 -1.0" size="0.8 2.2 0.1"/>
    </body>
  </worldbody>

  <actuator>
    <!-- U = (delta_e, delta_a, delta_r) = (left elevon, right elevon, rudder); zero gain: states only -->
    <general name="elevon_left" class="surface" site="aero_centre" gear="1 0 0 0 0 0"/>
    <general name="elevon_right" class="surface" site="aero_centre" gear="1 0 0 0 0 0"/>
    <general name="rudder" class="surface" site="aero_centre" gear="1 0 0 0 0 0"/>
  </actuator>
</mujoco>
