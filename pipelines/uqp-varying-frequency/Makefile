# Study uqp-varying-frequency: Agrawal & Chen 2004, Figs. 6-9. The plant and the 120 Hz tone
# are identified from an identification run (identification.toml); the three time-domain
# controllers are set up from that model and replayed on the varying-frequency run (study.toml:
# 100 Hz, a 40 Hz/s ramp to 140 Hz, 140 Hz). The paper's finding: the clear-box sine/cosine
# method, which re-estimates the frequency once per second, loses the ramp (Fig. 8); the
# adaptive basis follows it (Fig. 9); the LMS with its drive reference lies between (Fig. 7).
#
#   identification.toml -> id-log.h5 -> model.h5 --.
#   study.toml -> log.h5 ---------------------------+-> ff-<m>.h5 -> replay-<m>.h5 -> OUT/index.html
#
# Study parameters beyond the scenarios:
#   METHODS      the controllers compared (see ../time_domain.mk)
#   TRACKERS     the sine/cosine frequency re-estimations compared beside METHODS' sincos
#                (periodogram + tone fit): arx-modal, the paper's ARX modal re-identification
#                (replay-sincos-arx-modal.h5); empty drops it
#   SYN_<m>      extra `vibiso synthesize` options of controller m (see ../time_domain.mk; LMS:
#                step from the varying log's reference, error band 80-180 Hz as in
#                uqp-fixed-tone)
#   REPLAY_FLAGS extra `vibiso replay` options: the line metrics at the two held frequencies, and
#                the evaluation windows of the hold (2-4 s), the ramp (4-6 s) and the end (8-12 s)
#   TITLE        the report's title
# Common variables (VIBISO, RUN, OUT, WORK, DURATION, ...): see ../common.mk. DURATION applies to
# both runs; keep it >= 12 s or drop the windows it cuts (REPLAY_FLAGS).
STUDY := uqp-varying-frequency
include $(dir $(lastword $(MAKEFILE_LIST)))../common.mk
include $(PIPELINES)/time_domain.mk

REPLAY_FLAGS ?= --tones 100,140 --eval-window hold=2:4 --eval-window ramp=4:6 --eval-window late=8:12
TITLE ?= uqp-varying-frequency: a 40 Hz/s frequency ramp (Agrawal & Chen 2004, Figs. 6-9)

ID_FILE := $(STUDY_DIR)/identification.toml
ID_LOG := $(WORK)/id-log.h5

all: $(REPORT)

$(ID_LOG): $(ID_FILE) $(VIBISO) | $(WORK)
	$(SIMULATE)

$(eval $(value LOG_RULE))

$(MODEL): $(ID_LOG) $(ID_FILE) $(VIBISO)
	$(IDENTIFY)

# The sine/cosine controller with another frequency re-estimation (--tracker), beside METHODS.
TRACKERS ?= arx-modal
TRACKER_FFS := $(TRACKERS:%=$(WORK)/ff-sincos-%.h5)
REPLAYS += $(TRACKERS:%=$(WORK)/replay-sincos-%.h5)
$(TRACKER_FFS): $(WORK)/ff-sincos-%.h5: $(MODEL) $(VIBISO)
	$(VB) synthesize $(MODEL) --method sincos --tracker $* $(SYN_sincos) -o $@

$(eval $(value REPLAY_RULE))

$(eval $(value REPORT_RULE))
