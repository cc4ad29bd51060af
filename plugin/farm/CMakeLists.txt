# SPDX-License-Identifier: GPL-3.0-or-later
# Farm baking: the plan of a shot (guides, chunks, merge), the job folder, the step runner
# with retries, the Slurm back end (sbatch/scontrol/scancel) and the local runner.
hairsr_module(hairsr_farm
  SOURCES farm_plan.cpp process.cpp step_runner.cpp local_runner.cpp slurm.cpp farm_status.cpp
  PUBLIC_LIBS hairsr_base
  PRIVATE_LIBS hairsr_io_scene nlohmann_json::nlohmann_json)
# What each step of a plan runs (job scripts, the local runner): small, so a step does not pay
# for loading the bake's libraries.
add_executable(hairsr-farm-step farm_step_main.cpp)
target_link_libraries(hairsr-farm-step PRIVATE hairsr_farm)
