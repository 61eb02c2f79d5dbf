# Sensors that do not exist yet over Giza (seed §2.2, §4.1): a Pleiades-like pushbroom line on a 694 km orbit,
# looking 10 degrees backward, renders the scene from img1 alone; the same acquisition with butted arrays,
# detector offsets, a lens field and platform jitter beside it, with the displacement truth between the two and
# an RPC fitted to each image's exact model (in the GeoTIFF; gdalinfo shows it). Needs the Giza pipeline's
# registered views and mesh: make -f pipelines/giza.mk first (same OUT).
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk

BIN ?= build
OUT ?= giza-out
SENSORS ?= samples/sensors/giza-pushbroom.jsonl
RENDER := $(BIN)/tools/umbra-render --views $(OUT)/registered.jsonl --mesh $(OUT)/pyramid-registered.ply \
  --frame $(OUT)/frame.json --new $(SENSORS) --only img1.tif -k 2

.PHONY: all
all: $(OUT)/pushbroom/backward.json $(OUT)/pushbroom/backward-errors.json

$(OUT)/pushbroom/%.json: $(OUT)/registered.jsonl $(OUT)/pyramid-registered.ply $(SENSORS)
	mkdir -p $(OUT)/pushbroom
	$(RENDER) --new-view $* -o $(OUT)/pushbroom/$*.tif --truth depth,ground,mask$(if $(findstring errors,$*),$(comma)displacement) \
	  --previews > $@.tmp
	mv $@.tmp $@

comma := ,
