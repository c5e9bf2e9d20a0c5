// Rates and capacities of a simulated robot; the defaults are plausible for a Neato Botvac D7
// with one step = one second (about 2 h of cleaning on a charge).
#pragma once

#include <cstdint>

namespace roboclean::sim {

struct SimulatorConfig {
  double drain_per_travel_step = 100.0 / (4.0 * 3600);  // percent; 4 h of pure driving
  double drain_per_clean_step = 100.0 / (2.0 * 3600);   // percent; 2 h of vacuuming
  double charge_per_step = 100.0 / (2.5 * 3600);        // percent; 2.5 h from empty to full
  double low_battery = 15.0;                            // percent: abandon the run and go home
  double start_reserve = 5.0;    // percent above low_battery kept in hand when starting a zone
  double bin_capacity = 3000.0;  // dust units; a clean 10x10 zone yields 100
  double dust_per_cell = 1.0;    // dust units picked up from every cleaned cell
  double dirt_per_hour_per_1000_cells = 20.0;  // random dirt spots appearing on empty cells
  double dirt_units = 5.0;                     // dust units in one dirt spot
  uint64_t seed = 1;
};

}  // namespace roboclean::sim
