<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_mpc_ros</name>
  <version>0.1.0</version>
  <description>
    A virtual REMUS-100-class AUV flown by decoupled Laguerre model predictive control
    (speed, steering and depth autopilots after Prasad and Swarup), with a ROS-free
    numerical core, a plant-simulator node, three controller nodes and a launcher.
  </description>
  <maintainer email="dev@auv-mpc-ros.invalid">auv_mpc_ros developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <!-- Four dependencies have no rosdep key that we could confirm (rosdep install would fail
       on a made-up one), so they come from pip, as setup.py declares them:
       `pip install daqp rosbags "dask[distributed]" pyarrow`.
       DAQP is the QP solver (chosen by bench/bench_qp.py); rosbags writes the MCAP bags of
       `auv_mpc_launch --bag` and `auv_mpc_sim --bag`; Dask distributed runs
       `auv_mpc_campaign` and pyarrow writes its Parquet results table.  The tests also take
       clarabel from pip (`pip install clarabel`: the second QP solver of the QP fixtures).
       Installing compiles the plant kernels ahead of time with numba.pycc if a C compiler is
       there (auv_mpc_ros/core/kernels.py); without one numba compiles them at first use. -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
