# Tolerances of the golden-file test: `curesim compare GOLDEN RESULT --tolerances THIS_FILE`
# (file format and rules: README, "Comparing runs").
#
# On the machine and build that wrote the golden files a run is bitwise identical (README,
# "Reproducibility"), so there any tolerance passes. These are for another compiler, optimisation
# level, libm, Eigen or CPU: rounding then differs in the last bits (about 1e-16 relative per
# operation) and the loop carries that forward over 60 control steps. 1e-6 relative leaves many
# orders of magnitude for it, while a 0.05 % change of one parameter (the perturbation test:
# material.kp_over_sqrt_kt 0.186 -> 0.1861) fails by two orders of magnitude.
#
# Integer datasets (/controller/status, /controller/iterations) are exact under these: a different
# iteration count is a different solver path, worth a look before anything is loosened.
/: {rtol: 1.0e-6, atol: 1.0e-9}

# Temperatures sit on 298 K: a relative tolerance would hide changes of the few-kelvin rise, so
# these are absolute, 1 uK (the camera noise is 0.1 K).
/plant/temperature: {rtol: 0.0, atol: 1.0e-6}
/sensor/temperature: {rtol: 0.0, atol: 1.0e-6}
/metrics@peak_temperature: {rtol: 0.0, atol: 1.0e-6}
