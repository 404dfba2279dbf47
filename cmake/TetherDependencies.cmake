# Every dependency is a Debian package (deploy/install-deps.sh installs them), found the packaged way.

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CycloneDDS REQUIRED)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # DDS Security file checks (libssl-dev)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs highgui)
find_package(assimp REQUIRED)  # sim_robot's mesh collision geometry (libassimp-dev)

# Bullet: Debian's BulletConfig.cmake points at paths that do not exist; use the double-precision
# build through pkg-config instead (the library Tether's simulator needs anyway).
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)

if(TETHER_BUILD_TESTS)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
endif()

if(NOT TARGET urdfdom::urdfdom_model)
  message(FATAL_ERROR "urdfdom was found but does not export urdfdom::urdfdom_model")
endif()
