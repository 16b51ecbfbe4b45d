# Toolchain file: Cortex-M4F, hard float, newlib. Builds emgss_core only.
# It implies the firmware build: emgss_real = float (EMGSS_REAL_FLOAT=ON) and the UKF
# capacities of the deployed default models (`emgss calibrate` defaults: up to 8 channels with
# two features each and 2 joints with angle and velocity read-outs: n = 6, m = 20). A header
# from `emgss export-c --real float` states the capacities it needs and refuses a build with
# smaller ones; pass -DEMGSS_UKF_MAX_N=.. -DEMGSS_UKF_MAX_M=.. to change them (docs/firmware.md).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_C_FLAGS_INIT "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -ffunction-sections -fdata-sections")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# Cache defaults: a value given on the command line (-D) wins.
set(EMGSS_REAL_FLOAT ON CACHE BOOL "emgss_real is float (firmware) instead of double")
set(EMGSS_UKF_MAX_N 6 CACHE STRING "UKF state capacity")
set(EMGSS_UKF_MAX_M 20 CACHE STRING "UKF measurement capacity")
