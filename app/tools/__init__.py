"""The image tools above the renderers: normal maps (numpy and GPU) and their lit preview,
seamless tiling, the mipmap contact sheet, the shipped models."""
