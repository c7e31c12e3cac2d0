<!--
Giant-swing gymnast robot: a planar three-link chain hanging from a horizontal bar.

A template: lsq.swing.domain.get_model_and_assets fills the placeholder fields (in braces) from
GiantSwingTaskConfig, so the config is the one source of every number below.

Sources.
[1] Hara, Sakai, Ueda, Toyoda, Furutani, Yoshii (2009, 2011), Sakai et al. (2010),
    Toyoda et al. (2010): the LS-Q papers' giant-swing robot, a compact humanoid with
    arms, body and legs moving in one plane, free rotation of the hands on the bar,
    actuated shoulder and hip driven by hobby RC servos.
[2] docs/giant_swing.md, "The starting point": links 0.12 / 0.13 / 0.15 m, masses
    0.15 / 0.5 / 0.35 kg (arms / torso / legs; 0.40 m and 1.0 kg in all, a compact
    humanoid's size), position servos kp = 2 N m/rad, kv = 0.05 N m s/rad, bar damping
    0.001 and joint damping 0 N m s/rad.
[3] Hobby servos of compact humanoids stall at about 0.4-1.5 N m; the default torque
    limit, 1.3 N m, is the calibration search's pick, and the physics step, RK4 at
    12.5 ms, the timestep study's (docs/giant_swing.md).
Structure follows dm_control/suite/acrobot.xml.
-->
<mujoco model="giant_swing">
  <include file="./common/visual.xml"/>
  <include file="./common/skybox.xml"/>
  <include file="./common/materials.xml"/>

  <!-- No contacts [2]; no joint limits, so the model has no constraints and
       the constraint solver and its warm start are switched off (16% faster, same physics).
       Autoreset is off so that a diverged state shows as NaN instead of a silent reset. -->
  <option timestep="{timestep!r}" integrator="{integrator}" gravity="0 0 -9.81">
    <flag contact="disable" constraint="disable" warmstart="disable" autoreset="disable"/>
  </option>

  <default>
    <joint type="hinge" axis="0 1 0" damping="{joint_damping!r}"/>
    <geom type="capsule" contype="0" conaffinity="0" material="self"/>
    <site size="0.01" rgba=".9 .2 .2 1"/>
  </default>

  <worldbody>
    <light name="light" pos="0 -1 2" dir="0 1 -1"/>
    <geom name="floor" type="plane" size="1 1 .1" pos="0 0 0" material="grid"/>
    <!-- Side view of the plane of motion, and a wider view following the robot. -->
    <camera name="side" pos="0 -1.4 {bar_height!r}" xyaxes="1 0 0 0 0 1"/>
    <camera name="wide" mode="targetbody" target="bar" pos="0.8 -1.8 {camera_height!r}"/>
    <!-- The bar is fixed to the world (visual only). -->
    <body name="bar" pos="0 0 {bar_height!r}">
      <geom name="bar" type="cylinder" fromto="0 -0.12 0 0 0.12 0" size="0.008"
            material="decoration" mass="0"/>
      <site name="bar_centre" pos="0 0 0"/>
      <!-- Hands rotate freely on the bar: a passive hinge with small damping [1]. -->
      <body name="arms" pos="0 0 0">
        <joint name="hands" damping="{bar_damping!r}"/>
        <geom name="arms" fromto="0 0 0 0 0 {arm_end!r}" size="0.012" mass="{arm_mass!r}"/>
        <body name="torso" pos="0 0 {arm_end!r}">
          <joint name="shoulder"/>
          <geom name="torso" fromto="0 0 0 0 0 {torso_end!r}" size="0.03"
                mass="{torso_mass!r}"/>
          <body name="legs" pos="0 0 {torso_end!r}">
            <joint name="hip"/>
            <geom name="legs" fromto="0 0 0 0 0 {leg_end!r}" size="0.02" mass="{leg_mass!r}"
                  material="effector"/>
            <site name="toe" pos="0 0 {leg_end!r}"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Hobby-servo-like position servos with a torque limit [2, 3]. -->
  <actuator>
    <position name="shoulder" joint="shoulder" kp="{servo_kp!r}" kv="{servo_kv!r}"
              ctrlrange="{ctrl_low!r} {ctrl_high!r}" forcerange="{force_low!r} {force_high!r}"/>
    <position name="hip" joint="hip" kp="{servo_kp!r}" kv="{servo_kv!r}"
              ctrlrange="{ctrl_low!r} {ctrl_high!r}" forcerange="{force_low!r} {force_high!r}"/>
  </actuator>
</mujoco>
