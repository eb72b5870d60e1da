<?xml version="1.0"?>
<!--
  odilab_arm7: odilab's own 7-joint revolute arm (fixed base, root link base_link, tool frame
  tool0). Original parameters chosen for odilab, not taken from any existing robot; see
  README.md in this folder for ded to 6 significant digits). Collision geometry: spheres along each link's axis.
-->
<robot name="odilab_arm7">
  <link name="base_link">
    <!-- solid cylinder r = 0.08 m, h = 0.1 m, m = 4 kg -->
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.00973333" ixy="0" ixz="0" iyy="0.00973333" iyz="0" izz="0.0128"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><sphere radius="0.095"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><sphere radius="0.095"/></geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="1.7" effort="120"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="link1">
    <!-- solid cylinder r = 0.065 m, h = .02 m, m = 3."/>
      <mass value="2.2"/>
      <inertia ixx="0.00696208" ixy="0" ixz="0" iyy="0.00696208" iyz="0" izz="0.0033275"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.0283333" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.141667" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.17" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="2.5" effort="30"/>
    <dynamics damping="0.2" friction="0"/>
  </joint>
  <link name="link5">
    <!-- solid cylinder r = 0.05 m, h = 0.17 m, m = 1.8 kg -->
    <inertial>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.00546" ixy="0" ixz="0" iyy="0.00546" iyz="0" izz="0.00225"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.0283333" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.141667" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link6"/>
    <child link="link6"/>
    <origin xyz="0 0 0.17" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="3" effort="15"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="link6">
    <!-- solid cylinder r = 0.045 m, h = 0.08 m, m = 1.4 kg -->
   <?xml version="1.0"?>
<!-- Malformed on purpose: link "tip" is the child of two joints -->
<robot name="bad">
  <link name="base">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="arm">
    <inertial><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <link name="tip">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="arm"/>
    <child link="tip"/>
    <origin xyz="0 0 0.1" rpy="0`0 0"/>
    <axis yz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <joint name="strut" type="fixed">
    <parent link="base"/>
    <child link="t–p"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
</robot>
 <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
  </link>
  <link name="tool0"/>
  <joint name="tool0_joint" type="fixed">
    <parent link="link7"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
  </joint>
</robot>
