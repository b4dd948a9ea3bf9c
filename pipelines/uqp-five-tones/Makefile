# Study uqp-five-tones: the batch frequency-domain clear box (Agrawal & Chen 2004, section 3.3,
# Fig. 10) on five shaker tones, with full actuator authority, then the limited-authority study
# at U_MAX: the full design simply clipped by the actuators, each frequency cancelled fully or
# not (yes/no), and partial cancellation by the QP of eqs. 35-40.
#
#   study.toml -> log.h5 -> model.h5 -> ff-<design>.h5 -> replay-<case>.h5 -> OUT/index.html
#
# Study parameters beyond the scenario:
#   U_MAX        the actuator limit of the saturation study, V (full cancellation needs a
#                worst-case command of about 0.7 V on strut 1)
#   SYN_FLAGS    `vibiso synthesize` options common to every design (default: the method's
#                defaults: phase-cancellation law, learning gain 0.5, whole-period batch)
#   CASES        the replays: full (full authority, the UQP's 10 V amplifiers), eq32 (the
#                paper's eq. 32 as printed, gamma = 1 and g0 = 1, beside the default law at full
#                authority), clipped (the full design against actuators saturating at U_MAX),
#                yesno, qp
#   FF_<case>    the design each case replays (fdcb = no allocation, eq32, yesno, qp)
#   SAT_<case>   its `vibiso replay` saturation option
#   TITLE        the report's title
# Common variables (VIBISO, RUN, OUT, WORK, DURATION, ...): see ../common.mk.
STUDY := uqp-five-tones
include $(dir $(lastword $(MAKEFILE_LIST)))../common.mk

U_MAX ?= 0.35
SYN_FLAGS ?=
CASES ?= full eq32 clipped yesno qp
FF_full ?= fdcb
FF_eq32 ?= eq32
FF_clipped ?= fdcb
FF_yesno ?= yesno
FF_qp ?= qp
SAT_full ?=
SAT_eq32 ?=
SAT_clipped ?= --saturation $(U_MAX)
SAT_yesno ?= --saturation $(U_MAX)
SAT_qp ?= --saturation $(U_MAX)
TITLE ?= uqp-five-tones: frequency-domain clear box (Fig. 10) and partial cancellation at u_max = $(U_MAX) V

# The designs: fdcb (allocation none), eq32 (the literal law, no allocation) and the two
# allocations at U_MAX.
ALLOC_fdcb := none
ALLOC_eq32 := none --law eq32
ALLOC_yesno := yesno --u-max $(U_MAX)
ALLOC_qp := qp --u-max $(U_MAX)

DESIGNS := $(sort $(foreach c,$(CASES),$(FF_$(c))))
FFS := $(DESIGNS:%=$(WORK)/ff-%.h5)
REPLAYS := $(CASES:%=$(WORK)/replay-%.h5)

all: $(REPORT)

$(eval $(value LOG_RULE))

$(eval $(value MODEL_RULE))

$(FFS): $(WORK)/ff-%.h5: $(MODEL) $(VIBISO)
	$(VB) synthesize $(MODEL) --method fdcb --allocation $(ALLOC_$*) $(SYN_FLAGS) -o $@

# Each case's design is a prerequisite of its replay only.
$(foreach c,$(CASES),$(eval $(WORK)/replay-$(c).h5: $(WORK)/ff-$(FF_$(c)).h5))
$(REPLAYS): $(WORK)/replay-%.h5: $(MODEL) $(LOG) $(VIBISO)
	$(VB) replay --model $(MODEL) --ff $(WORK)/ff-$(FF_$*).h5 --log $(LOG) $(SAT_$*) -o $@

$(eval $(value REPORT_RULE))
