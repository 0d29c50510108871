$schema: "https://json-schema.org/draft/2020-12/schema"
description: binstress workflow configuration (params/config.yaml)
type: object
additionalProperties: false
required: [figures, zeta, effects]
$defs:
  labelled_scenes:
    type: object
    additionalProperties: false
    required: [scenes, labels]
    properties:
      scenes: {type: array, items: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_-]*$"}, minItems: 1}
      labels: {type: array, items: {type: string, pattern: "^[^']*$"}, minItems: 1}
properties:
  zeta: {type: number, minimum: 0, description: relative spread of every random effect}
  effects:
    type: object
    additionalProperties: {type: string}
    description: named effect sets (YAML mappings as text, ZETA replaced by zeta)
  figures:
    type: object
    properties:
      accuracy: {type: object, additionalProperties: false}
      noise_grid: {type: object, additionalProperties: false}
      field_grid: {type: object, additionalProperties: false}
      field_beyond: {type: object, additionalProperties: false}
      round_bins: {type: object, additionalProperties: false}
      hopper_charts: {type: object, additionalProperties: false}
      loads:
        type: object
        additionalProperties: false
        required: [scene]
        properties:
          scene: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_-]*$"}
      sde_accuracy: {type: object, additionalProperties: false}
      qmodel_distribution:
        type: object
        additionalProperties: false
        required: [scene]
        properties:
          scene: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_-]*$"}
      qmodel_contrast: {$ref: "#/$defs/labelled_scenes"}
      short_bin: {$ref: "#/$defs/labelled_scenes"}
      janssen_moments:
        type: object
        additionalProperties: false
        required: [friction, density]
        properties:
          friction: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_-]*$"}
          density: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_-]*$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [scene, walls]
      properties:
        scene: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_-]*$"}
        walls: {type: array, items: {enum: [coulomb, paper, periodic]}, minItems: 1}
        effects:
          oneOf:
            - {type: string}
            - {type: array, items: {type: string}, minItems: 1}
        phi: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 90}, minItems: 1}
        delta: {type: array, items: {type: number, minimum: 0, exclusiveMaximum: 90}, minItems: 1}
        zeta: {type: array, items: {type: number, minimum: 0}, minItems: 1}
