# Every vibiso study: make -C pipelines all [-jN] [VIBISO=...] [RUN=...] [REPORTS=...]
# Each study is a sub-make of its own folder (pipelines/README.md says what each reproduces);
# they share make's job slots, so -j runs stages of different studies side by side.
#
#   VIBISO   the vibiso binary (default: <project>/build/apps/vibiso/vibiso; a relative path is
#            taken relative to the project root, whatever directory make is started from)
#   RUN      a launcher put in front of every vibiso call, e.g. RUN='srun -n1 -c1' on Slurm
#   REPORTS  where the study folders go (default: <project>/reports): REPORTS/<study>/ is the
#            report, REPORTS/<study>-work/ the logs, models, feedforward and replay files
# VIBISO_REPORT, VIBISO_FLAGS, REPORT_FLAGS and DURATION are passed on to every study (see
# common.mk); OUT and WORK are per study, so give REPORTS here instead.
PIPELINES := $(patsubst %/,%,$(dir $(abspath $(lastword $(MAKEFILE_LIST)))))
ROOT := $(patsubst %/,%,$(dir $(PIPELINES)))
rootpath = $(if $(filter /%,$(1)),$(1),$(ROOT)/$(1))

STUDIES := uqp-fixed-tone uqp-varying-frequency uqp-five-tones naval-mount-adjoint \
           hampton-table1 sweep

VIBISO ?= build/apps/vibiso/vibiso
override VIBISO := $(call rootpath,$(VIBISO))
RUN ?=
REPORTS ?= reports
override REPORTS := $(patsubst %/,%,$(call rootpath,$(REPORTS)))

ifneq ($(filter command line,$(origin OUT) $(origin WORK)),)
$(error OUT and WORK name one study's folders; for all studies give REPORTS=DIR)
endif

.PHONY: all clean $(STUDIES) $(STUDIES:%=clean-%)
all: $(STUDIES)

$(STUDIES):
	$(MAKE) -C $(PIPELINES)/$@ VIBISO=$(VIBISO) OUT=$(REPORTS)/$@

clean: $(STUDIES:%=clean-%)
$(STUDIES:%=clean-%):
	$(MAKE) -C $(PIPELINES)/$(@:clean-%=%) OUT=$(REPORTS)/$(@:clean-%=%) clean
