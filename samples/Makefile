# Regenerate the sample meshes from the tools built in ../bin: make -C samples
all:
	$(MAKE) -C .. all
	HEXGEN=../bin/hexgen sh regenerate.sh .
.PHONY: all
