# Study hampton-table1: Hampton et al. 1992. Table I (the factor by which the proportional
# preview feedforward lowers the DC closed-loop gain, 125 weightings, beside the printed values),
# the Table I model's design with its Bode comparison (passive mount, LQR, LQR + feedforward),
# and the digital implementation of an acceleration-weighted design replayed on the simulated
# station (study.toml), with the LQR feedback alone and with the eq. 41 feedforward.
#
#   table1.csv                                       (vibiso lqff --table1)
#   sdof.h5                                          (the Table I model, W11 = W22 = W3 = 1)
#   study.toml -> log.h5 -> design-<d>.h5 -> replay-<d>.h5
#   sdof.h5 + design-*.h5 + replay-*.h5 -> OUT/index.html (vibiso report --table1)
#
# Study parameters beyond the scenario:
#   TABLE1_WEIGHTS  the Table I model's weights (paper units: per ft^2, (ft/s)^2)
#   REPLAY_MODEL    the design model of the replayed controllers (sdof-accel: the experiment
#                   acceleration weighted by rho, eq. 7)
#   REPLAY_WEIGHTS  its weights
#   DESIGNS         lqr (feedback only) and lqff (feedback + preview feedforward)
#   TONES           the station tones the replay metrics report, Hz
#   REPLAY_FLAGS    extra replay options: with the feedforward the acceleration rises ~40 dB above
#                   the passive mount's, so the divergence trip is widened to measure the run
#   TITLE           the report's title
# Common variables (VIBISO, RUN, OUT, WORK, DURATION, ...): see ../common.mk.
STUDY := hampton-table1
include $(dir $(lastword $(MAKEFILE_LIST)))../common.mk

TABLE1_WEIGHTS ?= --paper-units --w11 1 --w22 1 --w3 1
REPLAY_MODEL ?= sdof-accel
REPLAY_WEIGHTS ?= --rho 1e3 --w11 1e-3 --w22 0
DESIGNS ?= lqr lqff
LQFF_lqr ?= --feedback-only
LQFF_lqff ?=
TONES ?= 0.1,1,3.2,8.5
REPLAY_FLAGS ?= --divergence-db 80
TITLE ?= hampton-table1: LQR + optimal preview feedforward (Hampton et al. 1992), Table I and the replay

TABLE1 := $(WORK)/table1.csv
SDOF := $(WORK)/sdof.h5
DESIGN_FILES := $(DESIGNS:%=$(WORK)/design-%.h5)
REPLAYS := $(DESIGNS:%=$(WORK)/replay-%.h5)

all: $(TABLE1) $(REPORT)

$(TABLE1): $(VIBISO) | $(WORK)
	$(VB) lqff --table1 -o $@

$(SDOF): $(VIBISO) | $(WORK)
	$(VB) lqff --plant-model sdof $(TABLE1_WEIGHTS) -o $@

$(eval $(value LOG_RULE))

# The implementation runs at the log's rate.
$(DESIGN_FILES): $(WORK)/design-%.h5: $(LOG) $(VIBISO)
	$(VB) lqff --plant-model $(REPLAY_MODEL) --log $(LOG) $(REPLAY_WEIGHTS) $(LQFF_$*) -o $@

# No model file: the plant is the log's truth.
$(REPLAYS): $(WORK)/replay-%.h5: $(WORK)/design-%.h5 $(LOG) $(VIBISO)
	$(VB) replay --ff $< --log $(LOG) --tones $(TONES) $(REPLAY_FLAGS) -o $@

$(REPORT): $(SDOF) $(DESIGN_FILES) $(REPLAYS) $(VIBISO_REPORT) | $(WORK)
	$(VB_REPORT) report $(SDOF) $(DESIGN_FILES) $(REPLAYS) --table1 --title "$(TITLE)" $(REPORT_FLAGS) -o $(OUT)
