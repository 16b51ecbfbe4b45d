# Toolchain file: Cortex-M4F, hard float, newlib. Builds emgss_core only.
# It implies the firmware build: emgss_real = float (EMGSS_REAL_FLOAT=ON) and the capacities
# of the deployed default model (`emgss calibrate` defaults on 8 channels with two features
# each and 2 joints with angle and velocity read-outs of 16 lags: UKF n = 6, m = 20; 8
# channels, 2 joints, 256 linear and 256 quadratic read-out weights per joint, 8 muscle-joint
# pairs: one per channel). A header from
# `emgss export-c --real float` states the capacities it needs (its <NAME>_CAPS macro: the
# exact -D options) and refuses a build with smaller ones; pass them to fit another model
# (docs/firmware.md).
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
set(EMGSS_MAX_CH 8 CACHE STRING "estimator capacity: EMG channels (1..16)")
set(EMGSS_MAX_JOINTS 2 CACHE STRING "estimator capacity: joints (1..4)")
set(EMGSS_RIDGE_MAX 256 CACHE STRING "ridge read-out capacity: linear weights per joint (>= 1)")
set(EMGSS_RIDGE_QMAX 256 CACHE STRING "ridge read-out capacity: quadratic weights per joint (>= 1)")
set(EMGSS_MAX_PAIRS 8 CACHE STRING "estimator capacity: muscle-joint pairs of the joint model (1..32)")
set(EMGSS_KREAD_MAX_K 0 CACHE STRING "kernel read-out capacity: prototypes (0 = none; a model with one states its own, export-c CAPS)")
set(EMGSS_KREAD_MAX_DIM 0 CACHE STRING "kernel read-out capacity: inputs (0 = none)")
set(EMGSS_WC_TABLE_MAX 110 CACHE STRING "estimator capacity: values of the exported WC matrix (the 10 ms frame at 2 kHz: 110)")
