<?xml version="1.0"?>
<!--
  A mid-wheel-drive indoor power wheelchair with a seated user, in the size and mass class of
  common indoor power chairs: 0.64 m wide, 1.10 m long (anti-tip wheels to footrest), drive wheels
  of 0.33 m diameter on a 0.54 m track, 6 in (0.15 m) front casters, 120 kg chair and an 80 kg
  user (200 kg in all).

  Frame: base_link's origin is on the ground, below the middle of the drive axle; x forward,
  y left, z up (REP 103). Metres, kilograms, kg m^2.

  The drive wheels turn on continuous joints about +y, so a positive wheel speed rolls the chair
  forward; `effort` is the motor's peak torque at the wheel (N m) and `velocity` its top speed
  (rad/s). The swivel casters are modelled as frictionless spheres on fixed joints, which lets
  them roll in every direction as a swivel caster does. The rear anti-tip wheels ride 1 cm above
  the ground and only touch it when the chair pitches back. The user is a fixed link: torso,
  thighs and shins as boxes, with the mass of an 80 kg adult seated upright.
-->
<robot name="power_wheelchair">
  <material name="frame_grey">
    <color rgba="0.25 0.25 0.28 1.0"/>
  </material>
  <material name="seat_blue">
    <color rgba="0.15 0.22 0.45 1.0"/>
  </material>
  <material name="tyre_black">
    <color rgba="0.05 0.05 0.05 1.0"/>
  </material>
  <material name="skin">
    <color rgba="0.80 0.62 0.50 1.0"/>
  </material>

  <!-- Frame, batteries, motors, seat, back and footrest: 100 kg, centre of mass a little ahead
       of the drive axle (batteries sit forward) so the chair rests on its front casters. -->
  <link name="base_link">
    <inertial>
      <origin xyz="0.10 0 0.30" rpy="0 0 0"/>
      <mass value="100.0"/>
      <inertia ixx="3.77" ixy="0" ixz="0" iyy="7.02" iyz="0" izz="7.42"/>
    </inertial>
    <visual name="frame">
      <origin xyz="0.05 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.80 0.40 0.20"/></geometry>
      <material name="frame_grey"/>
    </visual>
    <visual name="seat">
      <origin xyz="0.0 0 0.48" rpy="0 0 0"/>
      <geometry><box size="0.50 0.64 0.10"/></geometry>
      <material name="seat_blue"/>
    </visual>
    <visual name="backrest">
      <origin xyz="-0.30 0 0.83" rpy="0 0 0"/>
      <geometry><box size="0.08 0.50 0.55"/></geometry>
      <material name="seat_blue"/>
    </visual>
    <visual name="footrest">
      <origin xyz="0.53 0 0.10" rpy="0 0 0"/>
      <geometry><box size="0.18 0.40 0.04"/></geometry>
      <material name="frame_grey"/>
    </visual>
    <collision name="frame">
      <origin xyz="0.05 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.80 0.40 0.20"/></geometry>
    </collision>
    <collision name="seat">
      <origin xyz="0.0 0 0.48" rpy="0 0 0"/>
      <geometry><box size="0.50 0.64 0.10"/></geometry>
    </collision>
    <collision name="backrest">
      <origin xyz="-0.30 0 0.83" rpy="0 0 0"/>
      <geometry><box size="0.08 0.50 0.55"/></geometry>
    </collision>
    <collision name="footrest">
      <origin xyz="0.53 0 0.10" rpy="0 0 0"/>
      <geometry><box size="0.18 0.40 0.04"/></geometry>
    </collision>
  </link>

  <!-- Drive wheels: 6 kg each (tyre, rim, hub), radius 0.165 m, width 0.08 m. The cylinder's
       axis is its z; rolled a quarter turn about x it lies along the axle (y). -->
  <link name="left_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.0"/>
      <inertia ixx="0.0440" ixy="0" ixz="0" iyy="0.0817" iyz="0" izz="0.0440"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.165" length="0.08"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.165" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0 0.27 0.165" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="60.0" velocity="8.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <link name="right_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.0"/>
      <inertia ixx="0.0440" ixy="0" ixz="0" iyy="0.0817" iyz="0" izz="0.0440"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.165" length="0.08"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.165" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.27 0.165" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="60.0" velocity="8.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <!-- Front swivel casters: 2 kg each, 0.15 m diameter. -->
  <link name="front_left_caster">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0045" ixy="0" ixz="0" iyy="0.0045" iyz="0" izz="0.0045"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.075"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.075"/></geometry>
    </collision>
  </link>
  <joint name="front_left_caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="front_left_caster"/>
    <origin xyz="0.42 0.20 0.075" rpy="0 0 0"/>
  </joint>

  <link name="front_right_caster">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0045" ixy="0" ixz="0" iyy="0.0045" iyz="0" izz="0.0045"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.075"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.075"/></geometry>
    </collision>
  </link>
  <joint name="front_right_caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="front_right_caster"/>
    <origin xyz="0.42 -0.20 0.075" rpy="0 0 0"/>
  </joint>

  <!-- Rear anti-tip wheels: 2 kg each with their arms, 0.10 m diameter, 1 cm above the ground. -->
  <link name="rear_left_antitip">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0020" ixy="0" ixz="0" iyy="0.0020" iyz="0" izz="0.0020"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <joint name="rear_left_antitip_joint" type="fixed">
    <parent link="base_link"/>
    <child link="rear_left_antitip"/>
    <origin xyz="-0.43 0.20 0.06" rpy="0 0 0"/>
  </joint>

  <link name="rear_right_antitip">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0020" ixy="0" ixz="0" iyy="0.0020" iyz="0" izz="0.0020"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <joint name="rear_right_antitip_joint" type="fixed">
    <parent link="base_link"/>
    <child link="rear_right_antitip"/>
    <origin xyz="-0.43 -0.20 0.06" rpy="0 0 0"/>
  </joint>

  <!-- The seated user, 80 kg; the link frame is on the seat cushion's top. -->
  <link name="occupant">
    <inertial>
      <origin xyz="0.05 0 0.27" rpy="0 0 0"/>
      <mass value="80.0"/>
      <inertia ixx="5.62" ixy="0" ixz="0" iyy="5.93" iyz="0" izz="3.02"/>
    </inertial>
    <visual name="torso_head">
      <origin xyz="-0.10 0 0.375" rpy="0 0 0"/>
      <geometry><box size="0.30 0.44 0.75"/></geometry>
      <material name="skin"/>
    </visual>
    <visual name="thighs">
      <origin xyz="0.20 0 0.07" rpy="0 0 0"/>
      <geometry><box size="0.45 0.38 0.14"/></geometry>
      <material name="skin"/>
    </visual>
    <visual name="shins">
      <origin xyz="0.48 0 -0.20" rpy="0 0 0"/>
      <geometry><box size="0.12 0.32 0.45"/></geometry>
      <material name="skin"/>
    </visual>
    <collision name="torso_head">
      <origin xyz="-0.10 0 0.375" rpy="0 0 0"/>
      <geometry><box size="0.30 0.44 0.75"/></geometry>
    </collision>
    <collision name="thighs">
      <origin xyz="0.20 0 0.07" rpy="0 0 0"/>
      <geometry><box size="0.45 0.38 0.14"/></geometry>
    </collision>
    <collision name="shins">
      <origin xyz="0.48 0 -0.20" rpy="0 0 0"/>
      <geometry><box size="0.12 0.32 0.45"/></geometry>
    </collision>
  </link>
  <joint name="occupant_joint" type="fixed">
    <parent link="base_link"/>
    <child link="occupant"/>
    <origin xyz="0 0 0.53" rpy="0 0 0"/>
  </joint>
</robot>
