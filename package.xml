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
  <!-- DAQP (dual active-set QP solver, chosen by bench/bench_qp.py) has no apt package.
       The key follows rosdistro's "<name>-pip" convention; if your rosdep sources do not
       know it, `pip install daqp` (setup.py declares it too). -->
  <exec_depend>python3-daqp-pip</exec_depend>
  <!-- auv_mpc_campaign: Dask distributed execution and the Parquet results table. -->
  <exec_depend>python3-dask</exec_depend>
  <exec_depend>python3-distributed</exec_depend>
  <exec_depend>python3-pyarrow-pip</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
