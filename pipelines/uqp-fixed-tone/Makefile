# Study uqp-fixed-tone: the three time-domain controllers of Agrawal & Chen 2004, section 4
# (multiple-error LMS, clear-box sine/cosine, clear-box adaptive basis) on the UQP with one
# 120 Hz shaker tone, each set up from one clear-box identification and replayed in closed loop
# against the plant. `make demo` at the project root runs this study into reports/demo/.
#
#   study.toml -> log.h5 -> model.h5 -> ff-<method>.h5 -> replay-<method>.h5 -> OUT/index.html
#
# Study parameters beyond the scenario (the scenario and the identification options are in
# study.toml):
#   METHODS      the controllers compared (see ../time_domain.mk)
#   SYN_<m>      extra `vibiso synthesize` options of controller m (see ../time_domain.mk: the
#                LMS adapts on the error band-passed to 80-180 Hz; the clear-box methods use
#                their defaults)
#   REPLAY_FLAGS extra `vibiso replay` options of every replay
#   TITLE        the report's title
# Common variables (VIBISO, RUN, OUT, WORK, DURATION, ...): see ../common.mk.
STUDY := uqp-fixed-tone
include $(dir $(lastword $(MAKEFILE_LIST)))../common.mk
include $(PIPELINES)/time_domain.mk

REPLAY_FLAGS ?=
TITLE ?= uqp-fixed-tone: multiple-error LMS and the time-domain clear box on a 120 Hz tone

all: $(REPORT)

$(eval $(value LOG_RULE))

$(eval $(value MODEL_RULE))

$(eval $(value REPLAY_RULE))

$(eval $(value REPORT_RULE))
