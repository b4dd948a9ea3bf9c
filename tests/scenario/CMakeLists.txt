vibiso_test(NAME scenario_test
  SOURCES disturbance_test.cc excitation_test.cc simulate_scenario_test.cc
  LIBS vibiso::scenario vibiso::plant vibiso::files vibiso::stages)
