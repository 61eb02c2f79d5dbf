# The light model on the light reference's scene family (issue 33): scenes umbra-make-light-scene --family draws
# (streets 3-14 m wide, buildings 3-26 m high with flat and gable roofs, albedos 0.05-0.8 with coloured, textured
# walls, skies from blue to grey, suns of 5-70 degrees, new views from nadir to 10 degrees above the horizon),
# rendered by Blender's Cycles with its default pixel filter (tests/data/light-family/SEED). Each scene goes through
# pipelines/light-reference.mk; the scenes of TUNE are the ones settings may be chosen on, those of HELD_OUT are
# only reported on. summary.md: per group and model, the worst relit pair and the worst pseudo-albedo, named.
#   make -f pipelines/light-family.mk BIN=build OUT=family-out
#   make -f pipelines/light-family.mk BIN=build OUT=family-out WHITE=fit      # the white level found, as on photos
# Render a scene's reference (Blender 3.4, about 10 min a scene on 2 cores):
#   make -f pipelines/light-family.mk BIN=build reference-SEED
#   make -f pipelines/light-family.mk BIN=build reference-SEED ONLY=src-low-a,src-low-b   # only these cameras
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk

BIN ?= build
OUT ?= family-out
# Seeds are offsets into one stream of draws (samples/light_scene_family.cpp): seeds less than about 200 apart
# share most of their draws (2 and 4 have the same suns and four of five wall colours), so the scenes reported on
# are 1000 apart from each other and from those tuned on.
TUNE ?= 1 2
HELD_OUT ?= 1001 2001 3001
MODELS ?= paper bounces4
WHITE ?= given
SEEDS := $(TUNE) $(HELD_OUT)
SCENE_PIPELINE := $(dir $(lastword $(MAKEFILE_LIST)))light-reference.mk
SUMMARY_JQ := $(dir $(lastword $(MAKEFILE_LIST)))light-family-summary.jq
# Options for every scene's fit (light-reference.mk's FIT_ARGS), passed on only when set here.
pass_fit_args = $(if $(filter command line environment,$(origin FIT_ARGS)),FIT_ARGS='$(FIT_ARGS)')

.PHONY: all
all: $(OUT)/summary.md

$(OUT)/family-%/summary.jsonl:
	$(MAKE) --no-print-directory -f $(SCENE_PIPELINE) BIN=$(BIN) FAMILY=$* OUT=$(OUT)/family-$* MODELS="$(MODELS)" WHITE=$(WHITE) \
	  $(pass_fit_args) $@ $(OUT)/family-$*/relit.png

reference-%:
	$(MAKE) --no-print-directory -f $(SCENE_PIPELINE) BIN=$(BIN) FAMILY=$* OUT=$(OUT)/family-$* $(if $(ONLY),ONLY=$(ONLY)) reference

# Every scene's lines, each tagged with its group.
$(OUT)/summary.jsonl: $(foreach s,$(SEEDS),$(OUT)/family-$(s)/summary.jsonl)
	{ $(foreach s,$(TUNE),jq -c '.group = "tune"' $(OUT)/family-$(s)/summary.jsonl;) \
	  $(foreach s,$(HELD_OUT),jq -c '.group = "held-out"' $(OUT)/family-$(s)/summary.jsonl;) } > $@.tmp
	mv $@.tmp $@

$(OUT)/summary.md: $(OUT)/summary.jsonl $(SUMMARY_JQ)
	{ echo "| group | model | relit sunlit, worst (dB) | relit sunlit, worst (dB, 8-bit sRGB) | relit was in shade, worst (dB) | relit shade, worst (dB) | albedo MAE sunlit, worst | albedo MAE shade, worst |"; \
	  echo "|---|---|---|---|---|---|---|---|"; \
	  for g in tune held-out; do for m in $(MODELS); do jq -rs --arg g $$g --arg m $$m --arg table errors -f $(SUMMARY_JQ) $<; done; done; \
	  echo; echo "The worst pairs (scene, view, sources' sun -> new sun):"; echo; \
	  echo "| group | model | relit sunlit | relit was in shade | relit shade | albedo sunlit | albedo shade |"; echo "|---|---|---|---|---|---|---|"; \
	  for g in tune held-out; do for m in $(MODELS); do jq -rs --arg g $$g --arg m $$m --arg table where -f $(SUMMARY_JQ) $<; done; done; } > $@.tmp
	mv $@.tmp $@
	@cat $@
