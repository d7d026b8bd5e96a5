# Stand-in for the study Makefile with the same interface (knobs OUT, SCALE, SPECIMENS, JOBS, RUN),
# used by tests/slurm/test_slurm.sh until the real `make study SCALE=tiny` runs end to end.
#   make -f tests/slurm/fake-study.mk study OUT=dir [SPECIMENS=n] [RUN=prefix] [FAIL=loose-002]
# Per specimen (dense-001.., loose-001..): generate -> load -> micro, each heavy recipe prefixed
# with $(RUN); fan-in stages (entropy, stationarity) over all specimens; a light figure recipe.
# Outputs are deterministic except their provenance (HDF5 /provenance, JSON "provenance").
# FAIL=<specimen> makes that specimen's load stage fail (as a diverging simulation would).
SHELL := bash
.SHELLFLAGS := -euo pipefail -c
.DELETE_ON_ERROR:
.SECONDARY:
MAKEFLAGS += --no-builtin-rules

OUT       ?= results
SCALE     ?= tiny
SPECIMENS ?= 2
JOBS      ?= 2
RUN       ?=
FAIL      ?=
SLEEP     ?= 0.3
STAGE     := $(dir $(lastword $(MAKEFILE_LIST)))fake-stage.sh
export FAKE_FAIL := $(FAIL)
export FAKE_SLEEP := $(SLEEP)

ids       := $(shell seq -f '%03g' 1 $(SPECIMENS))
specimens := $(foreach d,dense loose,$(addprefix $(d)-,$(ids)))
micro     := $(foreach s,$(specimens),$(OUT)/specimens/$(s)/micro.json)

.PHONY: study help
study: $(OUT)/stationarity.json $(OUT)/figures/ratio.svg
help:
	@echo "make -f $(lastword $(MAKEFILE_LIST)) study OUT=dir SPECIMENS=n RUN=prefix FAIL=specimen"

$(OUT)/specimens/%/assembly.h5: $(STAGE)
	@mkdir -p $(@D)
	$(RUN) bash $(STAGE) generate $* $@

$(OUT)/specimens/%/biaxial.h5: $(OUT)/specimens/%/assembly.h5
	$(RUN) bash $(STAGE) load $* $@ $<

$(OUT)/specimens/%/micro.json: $(OUT)/specimens/%/biaxial.h5
	$(RUN) bash $(STAGE) micro $* $@ $<

$(OUT)/entropy.h5: $(micro)
	$(RUN) bash $(STAGE) entropy - $@ $^

$(OUT)/stationarity.json: $(OUT)/entropy.h5 $(micro)
	$(RUN) bash $(STAGE) stationarity - $@ $^

$(OUT)/figures/ratio.svg: $(OUT)/stationarity.json
	@mkdir -p $(@D)
	printf '<svg xmlns="http://www.w3.org/2000/svg"><text>%s</text></svg>\n' \
	  "$$(grep -o '"values": \[[^]]*\]' $<)" >$@.tmp && mv $@.tmp $@
