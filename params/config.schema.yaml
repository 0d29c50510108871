$schema: "https://json-schema.org/draft/2020-12/schema"
description: binstress workflow configuration (params/config.yaml)
type: object
additionalProperties: false
properties:
  figures:
    type: object
    additionalProperties: false
    properties:
      janssen_moments:
        type: object
        additionalProperties: false
        required: [friction, density]
        properties:
          friction: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"}
          density: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"}
required: [figures]
