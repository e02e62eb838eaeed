<?xml version="1.0"?>
<!-- pamkit built-in planar two-legged jumping robot (URDF; same robot as jumping_robot.sdf).
     Sources: masses from thesis Table 5.1; links as uniform cylinders (l = 0.55 m, r = 0.02 m)
     with transverse inertia J = m(3r² + l²)/12 (thesis Eq. 5.1) and m r²/2 about the long axis;
     layout from the platform description in thesis §5. Moves in the world x–z plane (z up).
     Home pose (all joints 0): standing, legs straight, torso horizontal at z = 1.1 m, feet at
     x = ∓0.275 m, z = 0. The torso is the floating root; its frame is at the world origin at
     home here (URDF has no model-frame poses), at z = 1.1 m in the SDF. -->
<robot name="jumping_robot" xmlns:pamkit="urn:pamkit">
  <link name="shank_r">
    <inertial>
      <origin xyz="0 0 -0.275" rpy="0 0 0"/>
      <mass value="0.285"/>
      <inertia ixx="0.007212875" ixy="0" ixz="0" iyy="0.007212875" iyz="0" izz="0.000057"/>
    </inertial>
  </link>
  <link name="thigh_r">
    <inertial>
      <origin xyz="0 0 -0.275" rpy="0 0 0"/>
      <mass value="0.428"/>
      <inertia ixx="0.0108319666666667" ixy="0" ixz="0" iyy="0.0108319666666667" iyz="0" izz="0.0000856"/>
    </inertial>
  </link>
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.883"/>
      <inertia ixx="0.0001766" ixy="0" ixz="0" iyy="0.0223472583333333" iyz="0" izz="0.0223472583333333"/>
    </inertial>
  </link>
  <link name="thigh_l">
    <inertial>
      <origin xyz="0 0 -0.275" rpy="0 0 0"/>
      <mass value="0.428"/>
      <inertia ixx="0.0108319666666667" ixy="0" ixz="0" iyy="0.0108319666666667" iyz="0" izz="0.0000856"/>
    </inertial>
  </link>
  <link name="shank_l">
    <inertial>
      <origin xyz="0 0 -0.275" rpy="0 0 0"/>
      <mass value="0.285"/>
      <inertia ixx="0.007212875" ixy="0" ixz="0" iyy="0.007212875" iyz="0" izz="0.000057"/>
    </inertial>
  </link>

  <!-- Right side axes along −y, left side along +y: crouch θ is knee = +2θ, hip = −θ. -->
  <joint name="hip_r" type="revolute">
    <parent link="torso"/>
    <child link="thigh_r"/>
    <origin xyz="-0.275 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.6"/>
  </joint>
  <joint name="knee_r" type="revolute">
    <parent link="thigh_r"/>
    <child link="shank_r"/>
    <origin xyz="0 0 -0.55" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.2" upper="3.0"/>
  </joint>
  <joint name="hip_l" type="revolute">
    <parent link="torso"/>
    <child link="thigh_l"/>
    <origin xyz="0.275 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6"/>
  </joint>
  <joint name="knee_l" type="revolute">
    <parent link="thigh_l"/>
    <child link="shank_l"/>
    <origin xyz="0 0 -0.55" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="3.0"/>
  </joint>

  <!-- Feet: pin joints to the ground about the world y axis, at the shank ends. -->
  <pamkit:contact name="foot_r" link="shank_r" type="pin">
    <origin xyz="0 0 -0.55"/>
    <axis xyz="0 1 0"/>
  </pamkit:contact>
  <pamkit:contact name="foot_l" link="shank_l" type="pin">
    <origin xyz="0 0 -0.55"/>
    <axis xyz="0 1 0"/>
  </pamkit:contact>
</robot>
