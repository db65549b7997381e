cmake_minimum_required(VERSION 3.16)
project(ghv_msgs)

# Two ways to build this package:
#  * colcon in a real ROS 2 workspace: the ament/rosidl packages come from the sourced install;
#  * `pip install ./msg_defs` (scikit-build-core sets SKBUILD): the ament/rosidl packages come
#    from the ROS 2 wheels on PyPI, which unpack their CMake configs into the venv root.
# The wheel-only work-arounds below run only in the second case.

if(DEFINED SKBUILD)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  # The wheels' install prefix (the venv root) is four levels above ament_package's site-packages.
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c
      "import ament_package, pathlib; print(pathlib.Path(ament_package.__file__).resolve().parents[4])"
    OUTPUT_VARIABLE GHV_ROS_WHEEL_PREFIX
    OUTPUT_STRIP_TRAILING_WHITESPACE
    RESULT_VARIABLE _ghv_prefix_result)
  if(NOT _ghv_prefix_result EQUAL 0 OR NOT EXISTS "${GHV_ROS_WHEEL_PREFIX}/share/ament_cmake")
    message(FATAL_ERROR
      "ghv_msgs: cannot find the ROS 2 wheels' prefix from ament_package "
      "(got '${GHV_ROS_WHEEL_PREFIX}'). Install the build requirements of msg_defs/pyproject.toml.")
  endif()
  message(STATUS "ghv_msgs: ROS 2 wheel prefix ${GHV_ROS_WHEEL_PREFIX}")
  # rosidl finds the type support packages through the ament index at configure time, which
  # reads AMENT_PREFIX_PATH from the environment (not a CMake variable).
  list(PREPEND CMAKE_PREFIX_PATH "${GHV_ROS_WHEEL_PREFIX}")
  set(ENV{AMENT_PREFIX_PATH} "${GHV_ROS_WHEEL_PREFIX}")
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c "import numpy; print(numpy.get_include())"
    OUTPUT_VARIABLE GHV_NUMPY_INCLUDE
    OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

file(GLOB _ghv_msg_files RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS "msg/*.msg")
list(SORT _ghv_msg_files)

rosidl_generate_interfaces(${PROJECT_NAME}
  ${_ghv_msg_files}
  DEPENDENCIES std_msgs builtin_interfaces
)

if(DEFINED SKBUILD)
  # The wheels' exported targets carry include directories of the machine that built them
  # (e.g. /opt/python/cp311-cp311/include/python3.11). Replace every such missing absolute
  # directory by this interpreter's Python and NumPy include directories.
  set(_ghv_local_includes "${Python3_INCLUDE_DIRS}" "${GHV_NUMPY_INCLUDE}")
  get_directory_property(_ghv_imported IMPORTED_TARGETS)
  foreach(_tgt IN LISTS _ghv_imported)
    get_target_property(_dirs ${_tgt} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _dirs)
      continue()
    endif()
    set(_fixed "")
    set(_changed FALSE)
    foreach(_d IN LISTS _dirs)
      if(IS_ABSOLUTE "${_d}" AND NOT EXISTS "${_d}" AND NOT _d MATCHES "\\$<")
        list(APPEND _fixed ${_ghv_local_includes})
        set(_changed TRUE)
      else()
        list(APPEND _fixed "${_d}")
      endif()
    endforeach()
    if(_changed)
      list(REMOVE_DUPLICATES _fixed)
      set_target_properties(${_tgt} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_fixed}")
    endif()
  endforeach()

  # rosidl_generator_py installs an egg-info next to the wheel's dist-info; pip would see two
  # copies and a later uninstall would leave the libraries behind. Drop the egg-info.
  install(CODE "
    file(GLOB _ghv_egg \"\${CMAKE_INSTALL_PREFIX}/lib/python*/site-packages/ghv_msgs-*.egg-info\")
    if(_ghv_egg)
      file(REMOVE_RECURSE \${_ghv_egg})
    endif()
  ")
endif()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
