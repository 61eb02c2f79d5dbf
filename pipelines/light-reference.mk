# umbra's light model against a path tracer's (issue 14): the scene umbra-make-light-scene writes, rendered by
# Blender's Cycles (scripts/blender/render_light_reference.py; its outputs are REF), is taken as real photos.
# For every light model (MODELS), every sun the sources were rendered under and every new sun: the light fitted
# on the five source views, their pseudo-albedo scored against Cycles' albedo pass, and the two new views relit
# and scored against Cycles' render of them under the new sun (eval/light_score.hpp), with the time of each step.
# summary.md and cost.md are the tables, relit.png one new view relit by the first and the last model.
#   make -f pipelines/light-reference.mk BIN=build OUT=light-out           # every model
#   make -f pipelines/light-reference.mk BIN=build OUT=light-out MODELS="paper bounces2"
#   make -f pipelines/light-reference.mk BIN=build OUT=light-out error-vs-time   # bounces and rays swept, plotted
# Re-render the reference after a change of the scene (Blender 3.4, about 5 min on 2 cores):
#   make -f pipelines/light-reference.mk BIN=build reference
# ONLY=CAMERA,... renders those cameras only and keeps the others' renders (a camera added to the scene).
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk

BIN ?= build
OUT ?= light-out
# FAMILY=SEED: a scene of the family (umbra-make-light-scene --family; pipelines/light-family.mk runs them all and
# splits them into scenes tuned on and scenes only reported on); empty: the classic scene.
FAMILY ?=
REF ?= $(if $(FAMILY),tests/data/light-family/$(FAMILY),tests/data/light-reference)
SCENE_ARGS := $(if $(FAMILY),--family $(FAMILY))
SCENE_NAME := $(if $(FAMILY),family-$(FAMILY),classic)
MODELS ?= paper sky bounce1 bounces2 bounces3 bounces4 bounces6
# The suns and cameras are the reference's, as its scene file names them.
SUNS := $(shell jq -r '.suns[].name' $(REF)/scene.json 2> /dev/null)
NOVEL := $(shell jq -r '.cameras[] | select(.role == "novel") | .name' $(REF)/scene.json 2> /dev/null)
SOURCES := $(shell jq -r '.cameras[] | select(.role == "source") | .name' $(REF)/scene.json 2> /dev/null)
ifeq ($(filter reference,$(MAKECMDGOALS)),)
$(if $(SUNS),,$(error $(REF)/scene.json: no suns; render the reference first (make -f $(firstword $(MAKEFILE_LIST)) reference)))
endif
# The relit views' PSNR peak: the family's, a white sunlit open surface under the new sun (its brightest channel),
# so that scenes of any sun strength compare; the classic scene's, 1 (its tables in docs/light.md).
PEAK ?= $(if $(FAMILY),white,1)
# The tools' defaults throughout: the renders blend the two best pseudo-albedo sources and the fit takes the real
# sun's 0.53-degree disc, as Cycles renders it (scene.json's sun_angle_deg). Options for every render and fit:
RENDER_ARGS ?=
FIT_ARGS ?=
# The terms of each model beyond the paper's; every model knows the white level, so that every albedo is a
# reflectance and compares with Cycles' albedo pass.
TERMS_paper :=
TERMS_sky := --sky rays
TERMS_bounce1 := --sky rays --bounces 1
TERMS_bounces2 := --sky rays --bounces 2
TERMS_bounces3 := --sky rays --bounces 3
TERMS_bounces4 := --sky rays --bounces 4
TERMS_bounces6 := --sky rays --bounces 6
TERMS_rays16 := --sky rays --bounces 2 --sky-rays 16
TERMS_rays256 := --sky rays --bounces 2 --sky-rays 256
# Bounces and sky rays of each model, for the error against run time.
SWEEP := sky:0:64 bounce1:1:64 bounces2:2:64 bounces3:3:64 bounces4:4:64 bounces6:6:64 rays16:2:16 rays256:2:256
SCENE := $(OUT)/scene
# The sky fields, cast once for every fit, albedo and render that shares a model's sky terms (checked when read).
SKY_CACHE := --sky-cache $(OUT)/sky-cache
BLENDER_SCRIPT := $(dir $(lastword $(MAKEFILE_LIST)))../scripts/blender/render_light_reference.py
SUMMARY_JQ := $(dir $(lastword $(MAKEFILE_LIST)))light-reference-summary.jq

.PHONY: all reference error-vs-time
all: $(OUT)/summary.md $(OUT)/relit.png

# The scene, its views files naming REF's renders. A reference rendered from another scene is refused.
$(SCENE)/scene.json:
	$(BIN)/samples/umbra-make-light-scene $(SCENE) $(SCENE_ARGS) --renders $(abspath $(REF))
	@cmp -s $@ $(REF)/scene.json || { echo "$(REF) was rendered from another scene: make -f $(firstword $(MAKEFILE_LIST)) reference" >&2; rm -f $@; exit 1; }

reference:
	$(BIN)/samples/umbra-make-light-scene $(OUT)/reference-scene $(SCENE_ARGS) --renders $(abspath $(REF))
	blender -b --factory-startup -noaudio --python $(BLENDER_SCRIPT) -- $(OUT)/reference-scene $(REF) $(if $(ONLY),--only $(ONLY))

# The white level: WHITE=given, the scene's (below), or WHITE=fit, found by umbra-fit-light from the images as a
# real photo's must be (models with bounces; the others keep the scene's, their albedo is a reflectance only with it).
WHITE ?= given
white_arg = $(if $(and $(filter fit,$(WHITE)),$(findstring bounce,$(1))),fit,$(call white,$(2)))
# The white level of a sun: a white horizontal surface in the open, (E·sin(elevation) + π·L) / π per channel
# (white_levels: jq's array of them, for sun $(1)); `white` the channels as words, `white_peak` the brightest.
white_levels = $$(jq -r --arg s $(1) '.sun_irradiance as $$e | (.suns[] | select(.name == $$s) | .elevation_deg) as $$h \
  | [.sky_radiance[] | ($$e * ($$h * 3.141592653589793 / 180 | sin) + 3.141592653589793 * .) / 3.141592653589793] | $(2)' $(SCENE)/scene.json)
white = $(call white_levels,$(1),map(tostring) | join(" "))
white_peak = $(call white_levels,$(1),max)

# MODEL/SUN/light.json and the pseudo-albedo of the sources, each scored against the albedo pass.
$(OUT)/%/light.json $(OUT)/%/albedo.jsonl: $(SCENE)/scene.json
	mkdir -p $(OUT)/$*
	model=$(word 1,$(subst /, ,$*)); sun=$(word 2,$(subst /, ,$*)); views="$(SOURCES:%=--view %)"; \
	t0=$$(date +%s.%N); \
	$(BIN)/tools/umbra-fit-light --views $(SCENE)/sources.$$sun.jsonl $$views --mesh $(SCENE)/mesh.obj \
	  --sun $(SCENE)/$$sun.sun.json $(FIT_ARGS) $(SKY_CACHE) $(TERMS_$(word 1,$(subst /, ,$*))) --white $(call white_arg,$(word 1,$(subst /, ,$*)),$(word 2,$(subst /, ,$*))) \
	  -o $(OUT)/$*/light.json.tmp -q; \
	t1=$$(date +%s.%N); \
	$(BIN)/tools/umbra-albedo --views $(SCENE)/sources.$$sun.jsonl $$views --mesh $(SCENE)/mesh.obj --sun $(SCENE)/$$sun.sun.json \
	  --light $(OUT)/$*/light.json.tmp --out-dir $(OUT)/$*/albedo $(SKY_CACHE) -q > /dev/null; \
	t2=$$(date +%s.%N); \
	$(BIN)/tools/umbra-eval-light --views $(SCENE)/sources.$$sun.jsonl --mesh $(SCENE)/mesh.obj --sun $(SCENE)/$$sun.sun.json \
	  $(foreach v,$(SOURCES),--view $(v) --image $(OUT)/$*/albedo/$(v).albedo.tif --reference $(REF)/$(v).albedo.exr) -q \
	| jq -c --arg m $$model --arg s $$sun --arg scene $(SCENE_NAME) --argjson fit "$$(awk -v a=$$t0 -v b=$$t1 'BEGIN{print b-a}')" \
	    --argjson albedo "$$(awk -v a=$$t1 -v b=$$t2 'BEGIN{print b-a}')" \
	    '{kind: "albedo", scene: $$scene, model: $$m, source_sun: $$s, view, sunlit, shade, fit_seconds: $$fit, albedo_seconds: $$albedo}' \
	  > $(OUT)/$*/albedo.jsonl.tmp
	mv $(OUT)/$*/light.json.tmp $(OUT)/$*/light.json
	mv $(OUT)/$*/albedo.jsonl.tmp $(OUT)/$*/albedo.jsonl

# MODEL/SUN/relight.jsonl: both new views under every sun, from the sources under SUN, scored; and the error split
# between the light (umbra's light on Cycles' albedo) and the albedo (umbra's mapped albedo under Cycles' light).
$(OUT)/%/relight.jsonl: $(OUT)/%/light.json
	model=$(word 1,$(subst /, ,$*)); sun=$(word 2,$(subst /, ,$*)); \
	for new in $(SUNS); do \
	  times='{}'; \
	  for v in $(NOVEL); do \
	    t0=$$(date +%s.%N); \
	    $(BIN)/tools/umbra-render --views $(SCENE)/sources.$$sun.jsonl --mesh $(SCENE)/mesh.obj --new $(SCENE)/novel.jsonl \
	      --new-view $$v --albedo-dir $(OUT)/$*/albedo --light $(OUT)/$*/light.json --sun $(SCENE)/$$new.sun.json \
	      $(RENDER_ARGS) $(SKY_CACHE) -o $(OUT)/$*/$$v.$$new.exr --truth mask,albedo -q > /dev/null; \
	    t1=$$(date +%s.%N); \
	    times=$$(jq -c --arg v $$v --argjson t "$$(awk -v a=$$t0 -v b=$$t1 'BEGIN{print b-a}')" '.[$$v] = $$t' <<< "$$times"); \
	  done; \
	  peak=$(if $(filter white,$(PEAK)),$(call white_peak,$$new),$(PEAK)); \
	  $(BIN)/tools/umbra-eval-light --views $(SCENE)/novel.jsonl --mesh $(SCENE)/mesh.obj --sun $(SCENE)/$$new.sun.json \
	    --source-sun $(SCENE)/$$sun.sun.json --peak $$peak \
	    $(foreach v,$(NOVEL),--view $(v) --image $(OUT)/$*/$(v).$$new.exr --mask $(OUT)/$*/$(v).$$new.mask.png \
	      --reference $(REF)/$(v).$$new.exr --albedo-layer $(OUT)/$*/$(v).$$new.albedo.tif --reference-albedo $(REF)/$(v).albedo.exr) -q \
	  | jq -c --arg m $$model --arg s $$sun --arg n $$new --argjson t "$$times" --arg scene $(SCENE_NAME) --argjson peak $$peak \
	      '{kind: "relight", scene: $$scene, peak: $$peak, model: $$m, source_sun: $$s, new_sun: $$n, view, sunlit, shade, sunlit_was_shade, shade_was_sunlit, unmapped_pixels, light_only: (.light_only | {sunlit, sunlit_was_shade, shade}), albedo_only: (.albedo_only | {sunlit, sunlit_was_shade, shade}), render_seconds: $$t[.view]}'; \
	done > $@.tmp
	mv $@.tmp $@

RESULTS := $(foreach m,$(MODELS),$(foreach s,$(SUNS),$(OUT)/$(m)/$(s)/albedo.jsonl $(OUT)/$(m)/$(s)/relight.jsonl))

$(OUT)/summary.jsonl: $(RESULTS)
	cat $^ > $@.tmp
	mv $@.tmp $@

# Per model (light-reference-summary.jq): the worst relit view and sun pair and the worst pseudo-albedo
# (summary.md), and the time of each step (cost.md: apart, since times differ from run to run).
$(OUT)/summary.md $(OUT)/cost.md &: $(OUT)/summary.jsonl $(SUMMARY_JQ)
	{ echo "| model | relit sunlit PSNR, worst (dB) | relit was-shade-now-sunlit PSNR, worst (dB) | relit shade PSNR, worst (dB) | albedo MAE sunlit, worst | albedo MAE shade, worst |"; \
	  echo "|---|---|---|---|---|---|"; \
	  for m in $(MODELS); do jq -rs --arg m $$m --arg table errors -f $(SUMMARY_JQ) $<; done; } > $(OUT)/summary.md.tmp
	{ echo; echo "The relit error split: umbra's light on Cycles' albedo, and umbra's albedo under Cycles' light (worst PSNR, dB)."; echo; \
	  echo "| model | light only: sunlit | light only: was in shade | light only: shade | albedo only: sunlit | albedo only: was in shade | albedo only: shade |"; \
	  echo "|---|---|---|---|---|---|---|"; \
	  for m in $(MODELS); do jq -rs --arg m $$m --arg table parts -f $(SUMMARY_JQ) $<; done; } >> $(OUT)/summary.md.tmp
	{ echo "| model | fit, 5 views (s) | albedo, 5 views (s) | render, 320x240 (s) |"; echo "|---|---|---|---|"; \
	  for m in $(MODELS); do jq -rs --arg m $$m --arg table cost -f $(SUMMARY_JQ) $<; done; } > $(OUT)/cost.md.tmp
	mv $(OUT)/cost.md.tmp $(OUT)/cost.md
	mv $(OUT)/summary.md.tmp $(OUT)/summary.md
	@cat $(OUT)/summary.md $(OUT)/cost.md

# One new view relit by the first and the last of MODELS, between Cycles under the sources' sun and under the new
# one (sRGB previews side by side): where the sources were in shade the paper's model leaves the old shadows.
FIGURE_VIEW ?= $(if $(FAMILY),new-grazing,new-ssw)
FIGURE_FROM ?= $(if $(FAMILY),sun-low,sun30)
FIGURE_TO ?= $(if $(FAMILY),sun-high,sun60)
preview = --ch R,G,B --colorconvert linear sRGB
$(OUT)/relit.png: $(OUT)/$(firstword $(MODELS))/$(FIGURE_FROM)/relight.jsonl $(OUT)/$(lastword $(MODELS))/$(FIGURE_FROM)/relight.jsonl
	oiiotool $(REF)/$(FIGURE_VIEW).$(FIGURE_FROM).exr $(preview) \
	  $(OUT)/$(firstword $(MODELS))/$(FIGURE_FROM)/$(FIGURE_VIEW).$(FIGURE_TO).exr $(preview) \
	  $(OUT)/$(lastword $(MODELS))/$(FIGURE_FROM)/$(FIGURE_VIEW).$(FIGURE_TO).exr $(preview) \
	  $(REF)/$(FIGURE_VIEW).$(FIGURE_TO).exr $(preview) --mosaic:pad=4 4x1 -d uint8 -o $@.tmp.png
	mv $@.tmp.png $@

# The error against run time as bounces and sky rays per sample grow (every model of SWEEP): a CSV and a plot.
SWEEP_MODELS := $(foreach s,$(SWEEP),$(word 1,$(subst :, ,$(s))))
error-vs-time: $(OUT)/light-error-vs-time.png
$(OUT)/light-error-vs-time.csv: $(foreach m,$(SWEEP_MODELS),$(foreach s,$(SUNS),$(OUT)/$(m)/$(s)/albedo.jsonl $(OUT)/$(m)/$(s)/relight.jsonl)) \
                                $(dir $(lastword $(MAKEFILE_LIST)))light-error-vs-time.jq
	{ echo "model,bounces,rays,seconds,albedo_shade_mae,relit_shade_rmse,relit_was_shade_rmse"; \
	  for s in $(SWEEP); do IFS=: read -r m b r <<< "$$s"; \
	    cat $(OUT)/$$m/*/albedo.jsonl $(OUT)/$$m/*/relight.jsonl \
	    | jq -rs --arg m $$m --argjson bounces $$b --argjson rays $$r -f $(dir $(lastword $(MAKEFILE_LIST)))light-error-vs-time.jq; \
	  done; } > $@.tmp
	mv $@.tmp $@
$(OUT)/light-error-vs-time.png: $(OUT)/light-error-vs-time.csv $(dir $(lastword $(MAKEFILE_LIST)))light-error-vs-time.gnuplot
	gnuplot -e "csv='$<'; output='$@.tmp'" $(dir $(lastword $(MAKEFILE_LIST)))light-error-vs-time.gnuplot
	mv $@.tmp $@
