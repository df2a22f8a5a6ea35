// Texture units of the fixed-function programs. Keep in step with app.scene.MAX_TEXTURE_UNITS.
#define MAX_UNITS 2
