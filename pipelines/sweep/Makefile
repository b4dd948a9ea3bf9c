# Study sweep: batch use of vibiso. Sensor noise x clear-box damping threshold x controller on
# short (3 s) uqp-120hz runs (study.toml): 5 x 4 x 3 = 60 replays, aggregated into one
# attenuation table and one summary plot by a single `vibiso report` call.
#
# What it shows: the damping threshold decides which identified modes are "disturbances" and
# are removed from the plant model. The 120 Hz tone's damping ratio is ~1e-6 and the UQP's
# suspension modes (20-40 Hz) have 0.017-0.04, so any threshold between the two works; above
# 0.017 suspension modes are removed from the model too, the clear-box controllers then cancel
# against a wrong plant (they diverge: the sweep replays with --allow-divergence so a diverged
# run is recorded with status "diverged" instead of stopping the sweep) and the LMS, whose plant
# FIR comes from the same model, loses most of its attenuation. More sensor noise raises the
# floor every controller converges to.
#
#   study.toml -> log-n<N>.h5 -> model-n<N>-z<Z>.h5 -> ff-n<N>-z<Z>-<c>.h5
#              -> replay-n<N>-z<Z>-<c>.h5 (all) -> OUT/index.html
#
# Study parameters (the sweep's axes; each run's file names carry its values):
#   NOISES       sensor noise RMS per geophone, V (the study file's default is 2e-6 V)
#   THRESHOLDS   identify --damping-threshold values
#   CONTROLLERS  synthesize --method values; SYN_<c> their extra options (as uqp-fixed-tone)
#   REPLAY_FLAGS options of every replay: record diverged runs; the line metrics at the shaker's
#                120 Hz (by default a replay reports the model's tones, which for the high
#                thresholds include the suspension modes taken for disturbances)
#   TITLE        the report's title
# Common variables (VIBISO, RUN, OUT, WORK, DURATION, ...): see ../common.mk. A subset runs with
# e.g. make NOISES=2e-6 THRESHOLDS=0.01 (3 runs).
STUDY := sweep
include $(dir $(lastword $(MAKEFILE_LIST)))../common.mk

NOISES ?= 1e-6 2e-6 5e-6 1e-5 3e-5
THRESHOLDS ?= 1e-4 0.01 0.02 0.035
CONTROLLERS ?= melms sincos basis
SYN_melms ?= --error-band 80:180 --mu-fraction 0.01
SYN_sincos ?=
SYN_basis ?=
REPLAY_FLAGS ?= --allow-divergence --tones 120
TITLE ?= sweep: sensor noise x damping threshold x controller on uqp-120hz ($(or $(DURATION),3) s runs)

log = $(WORK)/log-n$(1).h5
model = $(WORK)/model-n$(1)-z$(2).h5
ff = $(WORK)/ff-n$(1)-z$(2)-$(3).h5
replay = $(WORK)/replay-n$(1)-z$(2)-$(3).h5

LOGS := $(foreach n,$(NOISES),$(call log,$(n)))
MODELS := $(foreach n,$(NOISES),$(foreach z,$(THRESHOLDS),$(call model,$(n),$(z))))
REPLAYS := $(foreach n,$(NOISES),$(foreach z,$(THRESHOLDS),$(foreach c,$(CONTROLLERS),$(call replay,$(n),$(z),$(c)))))

all: $(REPORT)

$(LOGS): $(WORK)/log-n%.h5: $(STUDY_FILE) $(VIBISO) | $(WORK)
	$(VB) simulate --scenario $(STUDY_FILE) --set sensor_noise.rms=$* $(SIM_FLAGS) -o $@

# $(call model_rule,NOISE,THRESHOLD)
define model_rule
$(call model,$(1),$(2)): $(call log,$(1)) $(STUDY_FILE) $(VIBISO)
	$$(VB) identify $$< --config $(STUDY_FILE) --damping-threshold $(2) -o $$@
endef

# $(call run_rules,NOISE,THRESHOLD,CONTROLLER): its feedforward file and its replay. melms
# reads the log's reference for its step-size bound.
define run_rules
$(call ff,$(1),$(2),$(3)): $(call model,$(1),$(2)) $(if $(filter melms,$(3)),$(call log,$(1))) $(VIBISO)
	$$(VB) synthesize $$< --method $(3) $(if $(filter melms,$(3)),--log $(call log,$(1))) $$(SYN_$(3)) -o $$@
$(call replay,$(1),$(2),$(3)): $(call ff,$(1),$(2),$(3)) $(call model,$(1),$(2)) $(call log,$(1)) $(VIBISO)
	$$(VB) replay --model $(call model,$(1),$(2)) --ff $$< --log $(call log,$(1)) $$(REPLAY_FLAGS) -o $$@
endef

$(foreach n,$(NOISES),$(foreach z,$(THRESHOLDS),$(eval $(call model_rule,$(n),$(z)))))
$(foreach n,$(NOISES),$(foreach z,$(THRESHOLDS),$(foreach c,$(CONTROLLERS),$(eval $(call run_rules,$(n),$(z),$(c))))))

$(REPORT): $(REPLAYS) $(VIBISO_REPORT) | $(WORK)
	$(WRITE_REPORT)
