# The evaluation loop on Giza (needs the Giza pipeline's outputs: make -f pipelines/giza.mk OUT=$(GIZA) first):
# stereo pairs rendered from the model textured by img1, the algorithm under test (ALGORITHM, default OpenCV's
# SGBM) run on them, its disparity and DSM scored against the model (pipelines/stereo.mk), then a study of how
# its error grows with base-to-height ratio, sun elevation, sensor noise and platform jitter: a table and a plot.
#   make -f pipelines/giza-stereo.mk GIZA=giza-out OUT=giza-out/stereo            three pairs
#   make -f pipelines/giza-stereo.mk GIZA=giza-out OUT=giza-out/stereo study      the study (study.tsv, study.png)
# SIZE and GSD scale every image (SIZE x SIZE pixels of GSD metres): the tests run SIZE=300 GSD=2.5.
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk

BIN ?= build
GIZA ?= giza-out
OUT ?= $(GIZA)/stereo
SIZE ?= 1600
GSD ?= 0.5
CELL ?= 1
DISTANCE ?= 3000
ALTITUDE ?= 5000
SPEED ?= 70
# Relief above the frame's origin (the pyramid's base), with a margin: it bounds the disparities searched.
RELIEF ?= 150
# A prefix for the render of every pair (e.g. -k 2).
RENDER_OPTIONS ?=
# The algorithm under test (pipelines/stereo.mk): give it with its $(LEFT_IMAGE) ... references unexpanded, e.g.
#   ALGORITHM='my-stereo $$(LEFT_IMAGE) $$(RIGHT_IMAGE) $$(ALGORITHM_OUTPUT)' on the command line.
ALGORITHM ?=

STEREO = $(MAKE) -f pipelines/stereo.mk BIN=$(BIN) VIEWS=$(GIZA)/registered.jsonl MESH=$(GIZA)/pyramid.ply \
  FRAME=$(GIZA)/frame.json SOURCE=img1.tif SOURCE_BUFFERS=$(GIZA)/buffers CELL=$(CELL) \
  $(if $(ALGORITHM),ALGORITHM='$(value ALGORITHM)')
# The item buffers of giza.mk's itembuf.jsonl (written before it) serve every render: 0.7 s a pair's image
# where casting them took 1.5 s.
INPUTS := $(GIZA)/registered.jsonl $(GIZA)/pyramid.ply $(GIZA)/frame.json $(GIZA)/itembuf.jsonl pipelines/stereo.mk

# The largest disparity of a pair of base-to-height ratio $(1) at height $(2) over the relief, in pixels, with 8
# to spare.
dmax = $(shell awk -v r=$(1) -v h=$(2) 'BEGIN { d = r * h * $(RELIEF) / ($(GSD) * (h - $(RELIEF))); printf "%d", d + 9 }')
# A rectified frame pair of base-to-height ratio $(1), centred on the pyramid.
frame_pair = PLAN='stereo --target 0 0 0 --distance $(DISTANCE) --base-to-height $(1) --rectified --centred \
  --width $(SIZE) --height $(SIZE) --focal $(shell awk 'BEGIN { print $(DISTANCE) / $(GSD) }')' DMIN=-8 DMAX=$(call dmax,$(1),$(DISTANCE))
# An along-track pushbroom pair looking 10 degrees forward and backward (base-to-height 0.35) from a flight line
# whose platform file is $(1).
ALONG_PITCH ?= 10
along_pair = PLAN='along-track --sensor $(OUT)/airborne-line.json --platform $(1) --pitch-deg $(ALONG_PITCH) \
  --lines $(SIZE)' NAME=along LEFT=along-forward RIGHT=along-backward AXIS=y DMIN=-8 \
  DMAX=$(call dmax,$(shell awk 'BEGIN { r = $(ALONG_PITCH) * 3.14159265 / 180; print 2 * sin(r) / cos(r) }'),$(ALTITUDE))

.PHONY: all study
all: $(OUT)/frame/summary.json $(OUT)/along/summary.json $(OUT)/along-jitter/summary.json

# The airborne line scanner and flight of samples/sensors/, scaled to SIZE detectors of GSD metres.
$(OUT)/airborne-line.json: samples/sensors/airborne-line.json
	mkdir -p $(OUT)
	jq --argjson n $(SIZE) --argjson gsd $(GSD) --argjson h $(ALTITUDE) --argjson v $(SPEED) \
	  '.arrays[0].detectors = $$n | .arrays[0].pitch_um = ($$gsd / $$h * .focal_length_mm * 1000) | .line_period_ms = ($$gsd / $$v * 1000)' $< > $@.tmp
	mv $@.tmp $@
# $(OUT)/flight-J.json: the flight with J microradians of jitter (pipelines/flight-jitter.jq).
$(OUT)/flight-%.json: samples/sensors/flight-over-giza-jitter.json pipelines/flight-jitter.jq
	mkdir -p $(OUT)
	jq --argjson j $* --argjson h $(ALTITUDE) --argjson v $(SPEED) -f pipelines/flight-jitter.jq $< > $@.tmp
	mv $@.tmp $@

JITTER ?= 40
$(OUT)/frame/summary.json: $(INPUTS)
	+$(STEREO) OUT=$(OUT)/frame $(call frame_pair,0.3) RENDER_OPTIONS='$(RENDER_OPTIONS)'
$(OUT)/along/summary.json: $(INPUTS) $(OUT)/airborne-line.json $(OUT)/flight-0.json
	+$(STEREO) OUT=$(OUT)/along $(call along_pair,$(OUT)/flight-0.json) RENDER_OPTIONS='$(RENDER_OPTIONS)'
$(OUT)/along-jitter/summary.json: $(INPUTS) $(OUT)/airborne-line.json $(OUT)/flight-$(JITTER).json
	+$(STEREO) OUT=$(OUT)/along-jitter $(call along_pair,$(OUT)/flight-$(JITTER).json) RENDER_OPTIONS='$(RENDER_OPTIONS)'

# The study: one parameter varied at a time about the frame pair (base-to-height 0.3, the image's own sun, no
# noise) or, for jitter, about the along-track pair.
BASE_TO_HEIGHT ?= 0.1 0.2 0.3 0.5 0.8
# Sun elevations (degrees) at azimuth SUN_AZIMUTH, relit from img1's pseudo-albedo with its fitted light, with
# SUN_NOISE of read noise: without noise a darker image matches as well as a bright one once stretched; what a
# low sun takes away is signal against the noise.
SUN_ELEVATION ?= 60 40 20 10 5
SUN_AZIMUTH ?= 240
SUN_NOISE ?= 10
# Read noise sigma in the images' DN (img1's ground is about 600 DN), with shot noise of 0.1 DN per DN.
NOISE ?= 0 10 20 40 80
JITTER_URAD ?= 0 10 20 40 80
STUDY_POINTS := $(foreach v,$(BASE_TO_HEIGHT),base-to-height/$(v)) $(foreach v,$(SUN_ELEVATION),sun-elevation/$(v)) \
  $(foreach v,$(NOISE),noise/$(v)) $(foreach v,$(JITTER_URAD),jitter/$(v))

toward_sun = $(shell awk -v e=$(1) -v a=$(SUN_AZIMUTH) 'BEGIN { r = 3.14159265 / 180; printf "%.6f %.6f %.6f", sin(a * r) * cos(e * r), cos(a * r) * cos(e * r), sin(e * r) }')
study_args_base-to-height = $(call frame_pair,$(1))
study_args_sun-elevation = $(call frame_pair,0.3) RENDER_OPTIONS='$(RENDER_OPTIONS) --albedo-dir $(GIZA)/albedo \
  --light $(GIZA)/light-img1.json --sky-view --toward-sun $(call toward_sun,$(1)) --noise-sigma $(SUN_NOISE) --noise-gain 0.1'
study_args_noise = $(call frame_pair,0.3) RENDER_OPTIONS='$(RENDER_OPTIONS) $(if $(filter 0,$(1)),,--noise-sigma $(1) --noise-gain 0.1)'
study_args_jitter = $(call along_pair,$(OUT)/flight-$(1).json) RENDER_OPTIONS='$(RENDER_OPTIONS)'
study_parameter = $(word 1,$(subst /, ,$(1)))
study_value = $(word 2,$(subst /, ,$(1)))

FRAME_POINTS := $(foreach p,$(filter-out jitter/%,$(STUDY_POINTS)),$(OUT)/study/$(p)/summary.json)
JITTER_POINTS := $(foreach p,$(filter jitter/%,$(STUDY_POINTS)),$(OUT)/study/$(p)/summary.json)
$(FRAME_POINTS): $(OUT)/study/%/summary.json: $(INPUTS)
	+$(STEREO) OUT=$(OUT)/study/$* $(call study_args_$(call study_parameter,$*),$(call study_value,$*))
$(JITTER_POINTS): $(OUT)/study/jitter/%/summary.json: $(INPUTS) $(OUT)/airborne-line.json $(OUT)/flight-%.json
	+$(STEREO) OUT=$(OUT)/study/jitter/$* $(call study_args_jitter,$*)

# One row per study point, then one panel per parameter: the DSM's errors (m) and the disparity's (px).
$(OUT)/study.tsv: $(foreach p,$(STUDY_POINTS),$(OUT)/study/$(p)/summary.json) pipelines/study-row.jq
	{ printf 'parameter\tvalue\tdisparity_mean_px\tdisparity_bad2\tdisparity_density\tdsm_mae_m\tdsm_rmse_m\tdsm_nmad_m\tdsm_completeness_1m\tpyramid_mae_m\n'; \
	  $(foreach p,$(STUDY_POINTS),jq -r --arg p $(call study_parameter,$(p)) --arg v $(call study_value,$(p)) \
	    -f pipelines/study-row.jq $(OUT)/study/$(p)/summary.json;) } > $@.tmp
	mv $@.tmp $@

$(OUT)/study.png: $(OUT)/study.tsv pipelines/study.gnuplot
	gnuplot -e "table='$<'; output='$@.tmp.png'" pipelines/study.gnuplot
	mv $@.tmp.png $@

study: $(OUT)/study.tsv $(OUT)/study.png
	@awk -F'\t' '{ printf "%-15s %-6s", $$1, $$2; for (i = 3; i <= NF; ++i) printf(NR == 1 ? " %s" : " %12.5g", $$i); print "" }' $(OUT)/study.tsv
