# Shared by the studies that compare the three time-domain controllers of Agrawal & Chen 2004,
# section 4 (multiple-error LMS, clear-box sine/cosine, clear-box adaptive basis) on the UQP
# (uqp-fixed-tone, uqp-varying-frequency), included after common.mk as
#   include $(PIPELINES)/time_domain.mk
#
# Variables (set on the command line, or by the study before the include):
#   METHODS      the controllers compared (default: all three)
#   SYN_<m>      extra `vibiso synthesize` options of controller m. The LMS takes its step-size
#                bound from LOG's reference (eq. 7) and adapts on the error band-passed to
#                80-180 Hz, which keeps the UQP's suspension modes out of its loop and allows a
#                ten times larger step (docs/algorithms.md, "Multiple-error LMS"); the clear-box
#                methods use their defaults.
# Sets FFS (WORK/ff-<m>.h5) and REPLAYS (WORK/replay-<m>.h5) for METHODS, and the rule that
# makes each of FFS from MODEL (and ff-melms.h5 from LOG too, for its reference).

METHODS ?= melms sincos basis
SYN_melms ?= --log $(LOG) --error-band 80:180 --mu-fraction 0.01
SYN_sincos ?=
SYN_basis ?=

FFS := $(METHODS:%=$(WORK)/ff-%.h5)
REPLAYS := $(METHODS:%=$(WORK)/replay-%.h5)

$(WORK)/ff-melms.h5: $(LOG)
$(FFS): $(WORK)/ff-%.h5: $(MODEL) $(VIBISO)
	$(VB) synthesize $(MODEL) --method $* $(SYN_$*) -o $@
