# Study naval-mount-adjoint: Hatonen et al. 2007. Adjoint MIMO repetitive control (eq. 6) on
# the naval mount converges slowly; the reason is the spread of the eigenvalues of G G* at the
# disturbance harmonics (Table 1): each direction contracts by |1 - b lambda_i| per period, and
# b is bounded by the largest lambda (Proposition 1). Three designs from one identification:
#   adjoint-paper  the paper's gain b = 8e-5 (ADJ_GAIN)
#   adjoint-bound  b at half of the Proposition-1 bound (vibiso's default): the fast directions
#                  converge in a few periods, the slow ones still need hundreds of thousands
#   svd            the faster variant: the frequency-domain clear box's svd learning law at the
#                  same harmonics, which normalises every direction (contraction 1 - gamma)
# adjoint-paper is also replayed against the identified model itself (replay-adjoint-paper-model,
# `replay --plant model`): without the model's error every direction whose predicted decay the
# 20 s record can resolve decays as predicted, which shows that the true-plant replay's slower
# directions differ from the prediction because the model is not the plant (docs/algorithms.md).
# The report adds the paper's own numbers (--hatonen2007): eq. 20's z_1, z_5 at b = 0.2963 and
# Table 1 in the paper's order beside the design's eigenvalues (the plant is fitted to Table 1).
#
#   study.toml -> log.h5 -> model.h5 -> ff-<design>.h5 -> replay-<design>.h5 -> OUT/index.html
# The report also reads ff-adjoint-paper.h5 for the predicted convergence and Table 1.
#
# Study parameters beyond the scenario:
#   HARMONICS  the disturbance frequencies, Hz
#   PERIOD     the repetition period of the adjoint law, samples (400 = 10 periods of 60 Hz at
#              2400 Hz: the plant's impulse response fits in the 400 Markov parameters)
#   ADJ_GAIN   the paper's adjoint gain b
#   DESIGNS    the designs compared; SYN_<design> their `vibiso synthesize` options
#   TITLE      the report's title
# Common variables (VIBISO, RUN, OUT, WORK, DURATION, ...): see ../common.mk.
STUDY := naval-mount-adjoint
include $(dir $(lastword $(MAKEFILE_LIST)))../common.mk

HARMONICS ?= 60,120,180
PERIOD ?= 400
ADJ_GAIN ?= 8e-5
DESIGNS ?= adjoint-paper adjoint-bound svd
SYN_adjoint-paper ?= --method adjoint --frequencies $(HARMONICS) --period $(PERIOD) --adjoint-gain $(ADJ_GAIN)
SYN_adjoint-bound ?= --method adjoint --frequencies $(HARMONICS) --period $(PERIOD) --gain-fraction 0.5
SYN_svd ?= --method fdcb --law svd --frequencies $(HARMONICS)
TITLE ?= naval-mount-adjoint: adjoint repetitive control, its eigenvalue spread, and the svd law (Hatonen et al. 2007)

FFS := $(DESIGNS:%=$(WORK)/ff-%.h5)
PREDICTION := $(filter $(WORK)/ff-adjoint-paper.h5,$(FFS))
REPLAYS := $(DESIGNS:%=$(WORK)/replay-%.h5) $(if $(PREDICTION),$(WORK)/replay-adjoint-paper-model.h5)

all: $(REPORT)

$(eval $(value LOG_RULE))

$(eval $(value MODEL_RULE))

$(FFS): $(WORK)/ff-%.h5: $(MODEL) $(VIBISO)
	$(VB) synthesize $(MODEL) $(SYN_$*) -o $@

$(filter-out %-model.h5,$(REPLAYS)): $(WORK)/replay-%.h5: $(WORK)/ff-%.h5 $(MODEL) $(LOG) $(VIBISO)
	$(VB) replay --model $(MODEL) --ff $< --log $(LOG) -o $@

$(WORK)/replay-adjoint-paper-model.h5: $(WORK)/ff-adjoint-paper.h5 $(MODEL) $(LOG) $(VIBISO)
	$(VB) replay --model $(MODEL) --ff $< --log $(LOG) --plant model -o $@

REPORT_FLAGS += --hatonen2007

$(REPORT): $(MODEL) $(PREDICTION) $(REPLAYS) $(VIBISO_REPORT) | $(WORK)
	$(WRITE_REPORT)
