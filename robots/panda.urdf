<?xml version="1.0"?>
<!--
  Franka Emika Panda, arm only (no hand), hitrack's own description (URDF, for
  KDL and MuJoCo).

  Sources (facts only, no file copied), as collected in the project's
  shared/reference/robots/panda.md:
  - kinematics: the MuJoCo Menagerie model franka_emika_panda/panda_nohand.xml
    (body pos/quat converted to URDF origin xyz/rpy);
  - rigid-body inertia (mass, centre of mass, full inertia about the centre of
    mass in the link axes): C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano,
    A. De Luca, "Dynamic Identification of the Franka Emika Panda Robot With
    Retrieval of Feasible Parameters Using Penalty-Based Optimization",
    IEEE RA-L 4(4), 2019, as used by that model;
  - joint ranges and maximum joint torques: as listed in the reference
    (Franka's data sheet);
  - velocity limits (URDF requires the attribute; hitrack does not use it):
    Franka's data sheet, 2.175 rad/s for joints 1-4 and 2.61 rad/s for 5-7.
  Each inertia is written in its principal axes (<inertial><origin rpy> and
  the principal moments, from an eigendecomposition of the published tensor,
  which each link's comment repeats; the two agree to 1e-15 kg m^2): MuJoCo
  2.2.2 diagonalises a full URDF inertia tensor itself only to about 1e-7
  relative accuracy, which would show up in `hitrack model-check` as a
  disagreement of M at that level.
  The source model's joint armature (0.1) and damping (1) belong to its own
  position servos and are left out.

  Conventions: the root link is `base` (the source's link0, fixed at the world
  origin; its inertia does not enter fixed-base dynamics and is omitted);
  every joint is revolute about the local z axis of its child link; `ee` is
  the flange, fixed on link7 at 0.107 m along z and turned 3*pi/4 about z (the
  source's "attachment" quat 0.3826834 0 0 0.9238795, rounded there to 7 digits).
  Visuals are simple cylinders at each centre of mass (no meshes); there are
  no collision shapes, no joint damping and no friction.
-->
<robot name="panda">
  <material name="panda_white"><color rgba="0.95 0.95 0.95 1"/></material>

  <link name="base">
    <visual>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.14"/></geometry>
      <material name="panda_white"/>
    </visual>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.1750"/>
  </joint>
  <link name="link1">
    <!-- published inertia about the com, link axes (Ixx Iyy Izz Ixy Ixz Iyz): 0.70337 0.70661 0.0091170 -0.00013900 0.0067720 0.019169 -->
    <inertial>
      <origin xyz="0.003875 0.002081 -0.04762" rpy="0.027577089643858868 -0.0093948593511462737 -0.012949202627609922"/>
      <mass value="4.970684"/>
      <inertia ixx="0.70343542923385682" iyy="0.70713701448860111" izz="0.0085245562775429148" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0.003875 0.002081 -0.04762" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
      <material name="panda_white"/>
    </visual>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.1750"/>
  </joint>
  <link name="link2">
    <!-- published inertia about the com, link axes (Ixx Iyy Izz Ixy Ixz Iyz): 0.0079620 0.028110 0.025995 -0.003925 0.010254 0.000704 -->
    <inertial>
      <origin xyz="-0.003141 -0.02872 0.003495" rpy="0.46004402663582739 0.41433125320918007 0.16551716085552978"/>
      <mass value="0.646926"/>
      <inertia ixx="0.002734250497989513" iyy="0.028300106936833842" izz="0.03103264256517662" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="-0.003141 -0.02872 0.003495" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
      <material name="panda_white"/>
    </visual>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.1750"/>
  </joint>
  <link name="link3">
    <!-- published inertia about the com, link axes (Ixx Iyy Izz Ixy Ixz Iyz): 0.037242 0.036155 0.01083 -0.004761 -0.011396 -0.012805 -->
    <inertial>
      <origin xyz="0.027518 0.039252 -0.066502" rpy="-0.37509545839163139 0.35378611395365234 -0.0059554743041389966"/>
      <mass value="3.228604"/>
      <inertia ixx="0.041479257270665607" iyy="0.041501388288610566" izz="0.0012463544407238223" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0.027518 0.039252 -0.066502" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
      <material name="panda_white"/>
    </visual>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.1750"/>
  </joint>
  <link name="link4">
    <!-- published inertia about the com, link axes (Ixx Iyy Izz Ixy Ixz Iyz): 0.025853 0.019552 0.028323 0.007796 -0.001332 0.008641 -->
    <inertial>
      <origin xyz="-0.05317 0.104419 0.027454" rpy="-0.54516974591168244 0.62654065816701032 0.16741070706915723"/>
      <mass value="3.587895"/>
      <inertia ixx="0.028148276242039767" iyy="0.010620083333833182" izz="0.034959640424127046" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="-0.05317 0.104419 0.027454" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
      <material name="panda_white"/>
    </visual>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.6100"/>
  </joint>
  <link name="link5">
    <!-- published inertia about the com, link axes (Ixx Iyy Izz Ixy Ixz Iyz): 0.035549 0.029474 0.008627 -0.002117 -0.004037 0.000229 -->
    <inertial>
      <origin xyz="-0.011953 0.041065 -0.038437" rpy="-0.044814897076373046 0.13901987254360729 -0.28689982179630391"/>
      <mass value="1.225946"/>
      <inertia ixx="0.036762538266730434" iyy="0.02885309126066157" izz="0.0080343704726079899" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="-0.011953 0.041065 -0.038437" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
      <material name="panda_white"/>
    </visual>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.6100"/>
  </joint>
  <link name="link6">
    <!-- published inertia about the com, link axes (Ixx Iyy Izz Ixy Ixz Iyz): 0.001964 0.004354 0.005433 0.000109 -0.001158 0.000341 -->
    <inertial>
      <origin xyz="0.060149 -0.014117 -0.010517" rpy="-0.17435000125009475 -0.29871567501647284 -0.077605255032701062"/>
      <mass value="1.666555"/>
      <inertia ixx="0.0015978650692349983" iyy="0.0043103737041972467" izz="0.0058427612265677586" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0.060149 -0.014117 -0.010517" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
      <material name="panda_white"/>
    </visual>
  </link>
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.6100"/>
  </joint>
  <link name="link7">
    <!-- published inertia about the com, link axes (Ixx Iyy Izz Ixy Ixz Iyz): 0.012516 0.010027 0.004815 -0.000428 -0.001196 -0.000741 -->
    <inertial>
      <origin xyz="0.010517 -0.004252 0.061597" rpy="-0.16143881785898279 0.137934620636503 -0.11924774632398967"/>
      <mass value="0.735522"/>
      <inertia ixx="0.01273449287472448" iyy="0.010105477144356223" izz="0.00451802998091931" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0.010517 -0.004252 0.061597" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
      <material name="panda_white"/>
    </visual>
  </link>

  <joint name="ee_joint" type="fixed">
    <parent link="link7"/>
    <child link="ee"/>
    <origin xyz="0 0 0.107" rpy="0 0 2.356194490192345"/>
  </joint>
  <link name="ee"/>
</robot>
