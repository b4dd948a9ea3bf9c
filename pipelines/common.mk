# Shared definitions of the vibiso studies, included by every pipelines/<study>/Makefile as
#   include $(dir $(lastword $(MAKEFILE_LIST)))../common.mk
# after the study has set STUDY. See pipelines/README.md.
#
# Variables (set on the command line, e.g. make VIBISO=... RUN='srun -n1 -c1' -j64):
#   VIBISO         the vibiso binary for every stage (default: <project>/build/apps/vibiso/vibiso)
#   VIBISO_REPORT  the binary for the `vibiso report` step (default: $(VIBISO))
#   RUN            a launcher put in front of EVERY vibiso call (default: empty), e.g.
#                  RUN='srun -n1 -c1' sends each job through Slurm
#   VIBISO_FLAGS   global vibiso flags of every call (default: --quiet; empty shows the summaries)
#   REPORT_FLAGS   extra `vibiso report` flags, e.g. --no-pdf
#   OUT            the report folder (default: <project>/reports/$(STUDY)); a relative path is
#                  taken relative to the project root
#   WORK           the study's logs, models, feedforward and replay files (default: $(OUT)-work;
#                  kept outside OUT because `vibiso report` replaces the whole OUT folder)
#   DURATION       if set, overrides the study file's duration_s (seconds) of every simulation
# Relative VIBISO/VIBISO_REPORT paths are also taken relative to the project root.
#
# Every rule has all its inputs as prerequisites: the binary, the study file, the files it
# reads. vibiso writes each output under a temporary name and renames it when complete, so an
# interrupted run leaves no file that looks finished, and make -j is safe. Make variables are
# not prerequisites: after changing one (DURATION, a method option), run make clean or make -B.

PIPELINES := $(patsubst %/,%,$(dir $(abspath $(lastword $(MAKEFILE_LIST)))))
ROOT := $(patsubst %/,%,$(dir $(PIPELINES)))
STUDY_DIR := $(PIPELINES)/$(STUDY)

# $(call rootpath,P): P if absolute, else P relative to the project root.
rootpath = $(if $(filter /%,$(1)),$(1),$(ROOT)/$(1))

VIBISO ?= build/apps/vibiso/vibiso
override VIBISO := $(call rootpath,$(VIBISO))
VIBISO_REPORT ?= $(VIBISO)
override VIBISO_REPORT := $(call rootpath,$(VIBISO_REPORT))
RUN ?=
VIBISO_FLAGS ?= --quiet
REPORT_FLAGS ?=
# OUT, WORK and DURATION are taken from the command line only: an environment variable of the
# same name (clusters often export WORK) must not redirect, or let `make clean` remove, a folder.
$(foreach v,OUT WORK DURATION,$(if $(filter environment%,$(origin $(v))),$(eval undefine $(v))))
OUT ?= reports/$(STUDY)
override OUT := $(abspath $(call rootpath,$(OUT)))
WORK ?= $(OUT)-work
override WORK := $(abspath $(call rootpath,$(WORK)))
# `make clean` removes OUT and WORK: refuse folders that hold anything else.
$(foreach d,$(OUT) $(WORK),$(if $(filter / $(ROOT) $(PIPELINES) $(STUDY_DIR) $(ROOT)/reports,$(d))$(filter $(d)/%,$(ROOT)),\
  $(error OUT/WORK = $(d): expected a folder of its own for the study's outputs)))
ifeq ($(OUT),$(WORK))
$(error WORK = OUT = $(OUT): `vibiso report` replaces OUT as a whole, so WORK must be another folder)
endif
DURATION ?=

# The simulate flags every study uses: the optional duration override.
SIM_FLAGS = $(if $(DURATION),--duration $(DURATION))

# Shorthands for recipes: one vibiso call, with the launcher and the global flags.
VB = $(RUN) $(VIBISO) $(VIBISO_FLAGS)
VB_REPORT = $(RUN) $(VIBISO_REPORT) $(VIBISO_FLAGS)
# The two first stages every study shares, as recipes, for the rules a study writes itself (the
# usual rules are below, as LOG_RULE and MODEL_RULE):
#   LOG: SCENARIO.toml $(VIBISO) | $(WORK)         -> $(SIMULATE)
#   MODEL: LOG IDENTIFY.toml $(VIBISO)              -> $(IDENTIFY)  (options from the toml)
SIMULATE = $(VB) simulate --scenario $< $(SIM_FLAGS) -o $@
IDENTIFY = $(VB) identify $< --config $(word 2,$^) -o $@
# The later stages' recipes, likewise:
#   replay-%.h5: ff-%.h5 MODEL LOG $(VIBISO)         -> $(REPLAY)  (with the study's REPLAY_FLAGS)
#   REPORT: INPUT.h5 ... $(VIBISO_REPORT) | $(WORK)  -> $(WRITE_REPORT): every prerequisite but
#           the binary, in the order the rule lists them, shown under the study's TITLE
REPLAY = $(VB) replay --model $(MODEL) --ff $< --log $(LOG) $(REPLAY_FLAGS) -o $@
WRITE_REPORT = $(VB_REPORT) report $(filter-out $(VIBISO_REPORT),$^) --title "$(TITLE)" \
  $(REPORT_FLAGS) -o $(OUT)

# The files most studies name alike: the study file, the simulated log, the identified model and
# the report's page (a study with other files names its own).
STUDY_FILE := $(STUDY_DIR)/study.toml
LOG := $(WORK)/log.h5
MODEL := $(WORK)/model.h5
REPORT := $(OUT)/index.html

# The rules most studies share, as written text: a study that has one writes
#   $(eval $(value LOG_RULE))
# where the rule would stand, after setting the variables it names (make then reads it as if
# written there, prerequisites expanded at that point). Others write their own rule.
#   LOG_RULE     LOG simulated from the study file
#   MODEL_RULE   MODEL identified from LOG with the study file's [identify] options
#   REPLAY_RULE  each of REPLAYS (WORK/replay-<x>.h5) from WORK/ff-<x>.h5, MODEL and LOG
#   REPORT_RULE  REPORT from MODEL and REPLAYS
define LOG_RULE
$(LOG): $(STUDY_FILE) $(VIBISO) | $(WORK)
	$(SIMULATE)
endef
define MODEL_RULE
$(MODEL): $(LOG) $(STUDY_FILE) $(VIBISO)
	$(IDENTIFY)
endef
define REPLAY_RULE
$(REPLAYS): $(WORK)/replay-%.h5: $(WORK)/ff-%.h5 $(MODEL) $(LOG) $(VIBISO)
	$(REPLAY)
endef
define REPORT_RULE
$(REPORT): $(MODEL) $(REPLAYS) $(VIBISO_REPORT) | $(WORK)
	$(WRITE_REPORT)
endef

.DEFAULT_GOAL := all
.PHONY: all
.DELETE_ON_ERROR:
.SUFFIXES:

$(WORK):
	mkdir -p $@

# A missing binary is a clear error rather than "no rule to make target".
$(sort $(VIBISO) $(VIBISO_REPORT)):
	@echo "vibiso binary $@ not found: build it (make build at the project root) or pass VIBISO=PATH" >&2
	@exit 2

.PHONY: clean
clean:
	rm -rf $(OUT) $(WORK)
