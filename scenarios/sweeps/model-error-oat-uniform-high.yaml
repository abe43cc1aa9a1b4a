# One-at-a-time sensitivity to model error on scenarios/uniform-high.yaml: the plant's truth as shipped,
# the model (what the DEKF and the MPC believe, README "Truth and model") off by -delta and then
# +delta in one parameter at a time. 1 + 11 x 2 = 23 runs, the first (`{}`) the exact model:
#   build/app/curesim sweep scenarios/sweeps/model-error-oat-uniform-high.yaml -j 2
# writes results/model-error-oat-uniform-high/run-0000.h5 ... run-0022.h5 and summary.csv (one row per
# case, the model value in its key's column). delta: +-20 % on the kinetics (kp_over_sqrt_kt,
# quantum_yield, absorptivity, photoinitiator), +-10 % on the thermal gain's factors (enthalpy,
# heat_capacity, monomer_initial), +-30 % on heat_loss, +-50 % on conductivity, +-5 mm on the
# source distance, +-3 K on the ambient temperature. scripts/robustness-study.sh runs it with the
# defaults and with the thermal gain G estimated, with the open-loop scan tuned on each model as
# the baseline (docs/robustness.md).
name: model-error-oat-uniform-high
scenario: ../uniform-high.yaml
cases:
  - {}                                               # exact model
  - {model.material.kp_over_sqrt_kt: 0.1488}         # truth 0.186 (m^3/(mol s))^0.5, -20 %
  - {model.material.kp_over_sqrt_kt: 0.2232}         #   +20 %
  - {model.material.quantum_yield: 0.48}             # truth 0.6, -20 %
  - {model.material.quantum_yield: 0.72}             #   +20 %
  - {model.material.absorptivity: 8.0}               # truth 10 m^2/mol, -20 %
  - {model.material.absorptivity: 12.0}              #   +20 %
  - {model.material.photoinitiator: 68.0}            # truth 85 mol/m^3, -20 %
  - {model.material.photoinitiator: 102.0}           #   +20 %
  - {model.material.enthalpy: 72000}                 # truth 80000 J/mol, -10 %
  - {model.material.enthalpy: 88000}                 #   +10 %
  - {model.material.heat_capacity: 5.364e7}          # truth 5.96e7 J/(m^3 K), -10 %
  - {model.material.heat_capacity: 6.556e7}          #   +10 %
  - {model.material.monomer_initial: 4500}           # truth 5000 mol/m^3, -10 %
  - {model.material.monomer_initial: 5500}           #   +10 %
  - {model.material.heat_loss: 280000}               # truth 400000 W/(m^3 K), -30 %
  - {model.material.heat_loss: 520000}               #   +30 %
  - {model.material.conductivity: 400}               # truth 800 W/(m K), -50 %
  - {model.material.conductivity: 1200}              #   +50 %
  - {model.source.distance: 0.045}                   # truth 0.05 m, -5 mm
  - {model.source.distance: 0.055}                   #   +5 mm
  - {model.material.ambient_temperature: 295}        # truth 298 K, -3 K
  - {model.material.ambient_temperature: 301}        #   +3 K
